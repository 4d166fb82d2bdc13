name: t
perception: {passthrough: {x_m: [0.6, 0.2]}}
