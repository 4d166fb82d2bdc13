name: t
trials: many
