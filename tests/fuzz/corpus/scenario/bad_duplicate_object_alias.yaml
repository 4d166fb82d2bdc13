name: t
objects:
  - &o {name: b, shape: sphere, size_mm: [50], mass_kg: 1, position_mm: [0, 0]}
  - *o
