name: t
camera: {width_px: 8}
