name: t
objects:
  - {name: b, shape: box, size_mm: [300, 0, 115], mass_kg: 1, position_mm: [0, 0]}
