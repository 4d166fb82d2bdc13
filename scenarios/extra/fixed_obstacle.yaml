# Object 2's box fixed to the floor (a kerb, a post): nothing the leg does moves it; the overload
# monitor must abort before any servo shuts down, and the leg must come back to stance
name: fixed_obstacle
description: "Object 2's box fixed to the floor: the overload monitor must abort before any shutdown"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], fixed: true, position_mm: [360, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: overload_abort, min_success_rate: 0.8}
