description: 'Study task puma_04 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): joint-space ends, 4 joints planned, track 0.94 m in T = 2.353 s (bare-robot track bound 2.13 s); dynamics-limited: the ILP at selection carries 7.122 kg of the 10.353 kg static capacity.'
xacro_args:
  shoulder_height: 0.0
payload_frame: tool
knots: 50
actuators:
  track:
    K1: 40.62
    K2: 6.15
  waist:
    K1: 10.02
    K2: 1.75
  shoulder:
    K1: 30.0
    K2: 4.68
  elbow:
    K1: 6.67
    K2: 1.45
limits:
  track:
  - 0.0
  - 2.0
  shoulder:
  - -2*pi/3
  - 2*pi/3
tolerances:
  eps1: 0.0001
  eps2: 0.001
  eps3: 0.001
weights:
  W: 1.0e4
max_iterations: 300
time: 2.353
joints:
  planned:
  - track
  - waist
  - shoulder
  - elbow
start:
  joints:
    track: 1.253
    waist: -0.0278
    shoulder: 0.2177
    elbow: -0.1417
goal:
  joints:
    track: 0.3135
    waist: -2.1341
    shoulder: 0.2007
    elbow: -0.0947
