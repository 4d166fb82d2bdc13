name: minimal
overload_threshold: 2500
