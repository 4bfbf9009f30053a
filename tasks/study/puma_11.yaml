description: 'Study task puma_11 (seed 1) on models/puma_track.urdf.xacro (shoulder_height 0): Cartesian ends, 3 joints planned, track 1.10 m in T = 2.732 s (bare-robot track bound 2.34 s); dynamics-limited: the ILP at selection carries 23.430 kg of the 26.948 kg static capacity.'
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
time: 2.732
joints:
  planned:
  - track
  - waist
  - shoulder
  prescribed:
    elbow:
      start: -2.0222
      goal: -2.4343
      profile: quintic
start:
  position:
  - 1.6745
  - -0.015
  - 0.5219
  guess:
    track: 1.771
    waist: 0.1541
    shoulder: 0.8261
goal:
  position:
  - 0.7934
  - 0.1349
  - 0.2945
  guess:
    track: 0.671
    waist: -2.3076
    shoulder: 0.6632
