name: t
objects:
  - {name: b, shape: sphere, size_mm: [50], mass_kg: .nan, position_mm: [0, 0]}
