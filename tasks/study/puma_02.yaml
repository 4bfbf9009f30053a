description: 'Study task puma_02 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): joint-space ends, 4 joints planned, track 1.08 m in T = 2.457 s (bare-robot track bound 2.33 s); dynamics-limited: the ILP at selection carries 5.806 kg of the 9.656 kg static capacity.'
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
time: 2.457
joints:
  planned:
  - track
  - waist
  - shoulder
  - elbow
start:
  joints:
    track: 0.4064
    waist: 1.2424
    shoulder: -0.3799
    elbow: 0.492
goal:
  joints:
    track: 1.4833
    waist: -2.2644
    shoulder: -0.234
    elbow: 0.2208
