name: t
expect: {outcome: won}
