seed: 7
faults:
  - {kind: compass_spike, share: 0.05}
  - kind: camera_black
    from_s: 20
    to_s: 30
  - {kind: encoder_glitch, magnitude: 300}
