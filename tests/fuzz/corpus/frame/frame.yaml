%YAML:1.0
---
# stereonav frame: rectified geometry, head angles, robot pose (docs/formats.md)
image_width: 640
image_height: 480
focal_px: 490.000000
cx_px: 320.000000
cy_px: 240.000000
baseline_m: 0.120000
doffs_px: 0.000000
pan_deg: 0.000000
tilt_deg: 28.647890
x_m: 0.000000
y_m: 0.000000
z_m: 0.000000
yaw_deg: 0.000000
pitch_deg: 0.000000
roll_deg: 0.000000
