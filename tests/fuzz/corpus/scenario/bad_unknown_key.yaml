name: t
seed: 3
colour: red
