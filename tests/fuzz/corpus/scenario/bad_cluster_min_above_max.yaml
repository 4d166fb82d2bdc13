name: t
perception: {clusters: {min_points: 100, max_points: 10}}
