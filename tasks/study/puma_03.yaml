description: 'Study task puma_03 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 0.92 m in T = 2.315 s (bare-robot track bound 2.14 s); dynamics-limited: the ILP at selection carries 4.322 kg of the 5.042 kg static capacity.'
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
time: 2.315
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.3156
      goal: -2.2782
      profile: quintic
start:
  position:
  - -0.1683
  - 0.0734
  - 0.1393
  guess:
    track: 0.2009
    waist: -0.1963
    shoulder: -0.0586
goal:
  position:
  - 0.9398
  - -0.0647
  - 0.372
  guess:
    track: 1.12
    waist: 0.3446
    shoulder: 0.6638
