name: every_key
description: "every key of a scenario, camera and perception included"
seed: 7
trials: 3
surface: concrete
robot: {x_mm: 10, y_mm: -5, yaw_deg: 2}
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 0.39, position_mm: [360, -30], yaw_deg: 10}
  - {name: can, shape: cylinder, size_mm: [80, 120], mass_kg: 0.3, position_mm: [420, 150], lying: true}
  - {name: ball, shape: sphere, size_mm: [60], mass_kg: 0.05, position_mm: [500, -200]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: dual_push
leg: both
attempts: 3
overload_threshold: {coxa: 3000, coxat: 3100, femur: 3200, tibia: 3300, tarsus: 3400}
camera:
  width_px: 424
  height_px: 240
  rate_hz: 15
  rgb: true
  noise: {enabled: true, axial: true, subpixel: 0.1, focal_baseline_px_mm: 21200, min_depth_mm: 195,
          max_depth_m: 10, dead_band: true, flying_pixels: true, flying_edge_mm: 40,
          flying_probability: 0.3, depth_unit_mm: 1}
perception:
  pixel_stride: 2
  edge_filter: {enabled: true, jump_per_m: 0.03, reach_px: 2}
  passthrough: {x_m: [0.20, 0.65], y_m: [-0.35, 0.35], z_m: [-0.30, 0.10]}
  voxel_grid: {leaf_m: 0.01}
  ground: {distance_m: 0.015, max_tilt_deg: 15, max_iterations: 200, probability: 0.99, min_points: 50, seed: 1}
  clusters: {tolerance_m: 0.02, min_points: 20, max_points: 25000, min_height_m: 0.05, fringe_fraction: 0.1}
  search: {radius_m: 0.05, step_m: 0.05}
expect: {outcome: overload_abort, min_success_rate: 0.5}
