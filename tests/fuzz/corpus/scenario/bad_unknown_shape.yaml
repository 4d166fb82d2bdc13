name: t
objects:
  - {name: b, shape: cone, size_mm: [1], mass_kg: 1, position_mm: [0, 0]}
