description: 'Study task puma_06 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 1.03 m in T = 2.462 s (bare-robot track bound 2.27 s); dynamics-limited: the ILP at selection carries 12.616 kg of the 20.883 kg static capacity.'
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
    bounded: false  # as in tasks/puma_dynamics.yaml: the elbow cannot hold the arm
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
time: 2.462
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.3275
      goal: -2.4966
      profile: quintic
start:
  position:
  - 1.1151
  - 0.142
  - 0.3651
  guess:
    track: 1.1725
    waist: -1.1867
    shoulder: 0.7666
goal:
  position:
  - 0.3314
  - 0.0845
  - 0.2368
  guess:
    track: 0.1384
    waist: -2.7288
    shoulder: 0.5211
