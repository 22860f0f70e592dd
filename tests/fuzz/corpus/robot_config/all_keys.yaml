estimator: complex   # dead_reckoning, compass, complex, ekf, complex_vo, ekf_vo

odometry:   # the encoder geometry the estimators believe (calibrate-odometry --write-config fills it in)
  wheel_base_m: 0.26   # B of eq. 2-4 [m]
  left_wheel_radius_m: 0.05   # [m]
  right_wheel_radius_m: 0.05   # [m]
  ticks_per_rev: 2048
  counter_bits: 16

complex:   # complex positioning, eq. 6-8 (docs/positioning.md)
  averaging_distance_m: 5   # eq. 8's mean forgets over this distance travelled [m]
  gate_deg: 20.0535   # reject a correction this far from the running one [deg]
  prior_distance_m: 0.5   # weight of the start heading, as if measured over this distance [m]
  max_drift_deg_per_m: 1.71887   # the trend's slope bound: what the encoders can drift [deg/m]
  reacquire_distance_m: 1.5   # re-acquire after gated corrections this long ... [m]
  reacquire_spread_deg: 2.86479   # ... that agree within this (std; 0 = never) [deg]
  visual_gate_deg: 45   # complex_vo: reject a camera heading change this far from the encoders' [deg]
  visual_averaging_distance_m: 100   # complex_vo: eq. 8's mean forgets over this distance [m]
  visual_prior_distance_m: 100   # complex_vo: weight of the start heading [m]
  slip_share: 0.07
  slip_window_m: 0.5
  follow_trend: false
  field_gate: true

ekf:   # the extended Kalman filter (pose + compass bias)
  heading_noise_per_m: 0.05   # encoder heading random walk [rad/sqrt(m)]
  position_noise_per_m: 0.01   # [m/sqrt(m)]
  bias_noise_per_m: 0.002   # compass bias random walk [rad/sqrt(m)]
  compass_sigma_deg: 4.98473   # compass error: noise, what calibration leaves, iron's distortion [deg]
  compass_correlation_m: 1   # the compass error's correlation length: readings within it are one measurement [m]
  initial_bias_sigma_deg: 2.86479   # [deg]
  initial_heading_sigma_deg: 0.0572958   # the start heading's uncertainty [deg]
  visual_sigma_deg: 0.171887   # ekf_vo: noise of the camera's heading change between two frames [deg]
  visual_gate_deg: 45   # ekf_vo: reject a camera heading change this far from the filter's [deg]
  gate_chi2: 9   # Mahalanobis gate on the compass
  reacquire_after: 40
  field_gate: true

field:   # the earth field the compass should see after calibration; readings far off are iron (complex and ekf)
  horizontal: 1   # horizontal magnitude [the calibration's units]
  inclination_deg: 60.0001   # dip below the horizon [deg]
  magnitude_tolerance: 0.1   # relative
  inclination_tolerance_deg: 9.99811   # [deg]

robot:   # a real robot's devices (run --robot serial); --robot serial:PATH, --camera, --calib override
  port: ""   # the board's serial port (docs/protocol.md)
  baud: 115200
  camera: ""   # the stereo source (docs/cameras.md)
  calib: ""   # its calibration (stereonav calibrate), or a KITTI calib.txt
