name: t
seed: [3
