# Simulated Dynamixel servos of the Weaver-like robot (every joint the same model).
# Read by the simulation (src/sim/servo.cc); figures from ../shared/ROBOT.md unless noted.
servo:
  model: MX-106
  stall_torque_nm: 8.4          # MX-106 at 12 V; also the joint effort limit in the URDF
  no_load_speed_rad_s: 2.356    # MX-106 at 12 V
  # Position loop. The motor is driven at duty u = clamp(kp/stall * error + ff * qd_goal/w0, -1, 1)
  # and produces stall * (u - qd / w0): a DC motor's torque-speed line. That gives the torque
  # saturation at stall, the speed limit at no load, and back-EMF damping (stall / w0 = 3.6 N m s).
  kp_nm_per_rad: 80             # full duty at 6 deg of error (our choice; a Dynamixel's default
                                # P gain gives full duty at 5 to 12 deg)
  velocity_feedforward: 1.0     # 0..1, share of the goal velocity fed forward (Dynamixel
                                # "feedforward 1st gain"); 1 cancels the back-EMF lag
  # Effort reading on the paper's dimensionless scale.
  # Mapping "present_load": the load register (0..1023, a fraction of the maximum torque) times
  # 4.5, as the CSIRO Dynamixel driver of the paper's time reported it: effort = 4603 * tau / stall.
  # Chosen over the present-current mapping because it is what the paper's effort values were:
  # the paper (2020) reported load, and the 3200 / 3500 figures were read on that scale.
  # MX-106: 3200 is 5.84 N m, 3500 is 6.39 N m.
  effort_mapping: present_load
  effort_full_scale: 4603       # 1023 * 4.5
  effort_quantum: 4.5           # one load register count
  effort_noise_counts: 2.0      # standard deviation of the reading, register counts
  reading_latency_cycles: 1     # a reading reaches the controller one bus cycle late
  bus_period_s: 0.01            # the controller's 100 Hz bus cycle; readings are peak-held over it
  shutdown_effort: 3500         # |effort| >= this: torque off until the scenario is reset
