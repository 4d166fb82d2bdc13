# Object 2's box at 5 kg: too heavy to sweep; the overload monitor must abort before any shutdown
name: heavy_box
description: "Object 2's box at 5 kg: too heavy to sweep; the overload monitor must abort before any shutdown"
seed: 1
trials: 10
surface: carpet
objects:
  - {name: box, shape: box, size_mm: [300, 224, 115], mass_kg: 5.0, position_mm: [360, -30]}
randomize: {position_mm: 10, yaw_deg: 5, friction_frac: 0.1}
behaviour: push_aside
leg: auto
expect: {outcome: overload_abort, min_success_rate: 0.8}
