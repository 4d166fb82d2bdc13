name: "a b"
