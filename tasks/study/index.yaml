seed: 1
qualification:
  min_capacity_kg: 1.0
  min_payload_kg: 0.5
  dynamics_ratio: 0.9
  track_bound_factor: 1.05
  puma_loaded_bound_factor: 1.1
  selection_iterations:
    puma: 300
    ur5: 150
  method: ilp, the task's tolerances and knots
robots:
  puma:
    model: models/puma_track.urdf.xacro
    examined: 98
    tasks:
    - file: puma_01.yaml
      model: models/puma_track.urdf.xacro
      candidate: 15
      family: cartesian
      figures:
        static_capacity_kg: 29.547144
        track_travel_m: 1.101636
        track_bound_s: 2.217439
        loaded_track_bound_s: 2.891374
        guess_payload_kg: 0.0
        selection_payload_kg: 10.751385
        selection_iterations: 155
        selection_wall_s: 12.237275
    - file: puma_02.yaml
      model: models/puma_track.urdf.xacro
      candidate: 22
      family: joints
      figures:
        static_capacity_kg: 9.656014
        track_travel_m: 1.0769
        track_bound_s: 2.325405
        loaded_track_bound_s: 2.55852
        guess_payload_kg: 0.0
        selection_payload_kg: 5.80606
        selection_iterations: 266
        selection_wall_s: 28.853636
    - file: puma_03.yaml
      model: models/puma_track.urdf.xacro
      candidate: 31
      family: cartesian
      figures:
        static_capacity_kg: 5.041523
        track_travel_m: 0.919193
        track_bound_s: 2.142064
        loaded_track_bound_s: 2.266927
        guess_payload_kg: 0.0
        selection_payload_kg: 4.322031
        selection_iterations: 188
        selection_wall_s: 18.05141
    - file: puma_04.yaml
      model: models/puma_track.urdf.xacro
      candidate: 38
      family: joints
      figures:
        static_capacity_kg: 10.352705
        track_travel_m: 0.9395
        track_bound_s: 2.13292
        loaded_track_bound_s: 2.395837
        guess_payload_kg: 0.0
        selection_payload_kg: 7.122405
        selection_iterations: 203
        selection_wall_s: 20.823338
    - file: puma_05.yaml
      model: models/puma_track.urdf.xacro
      candidate: 49
      family: cartesian
      figures:
        static_capacity_kg: 8.167509
        track_travel_m: 1.10004
        track_bound_s: 2.298545
        loaded_track_bound_s: 2.523797
        guess_payload_kg: 0.0
        selection_payload_kg: 7.276301
        selection_iterations: 81
        selection_wall_s: 7.722244
    - file: puma_06.yaml
      model: models/puma_track.urdf.xacro
      candidate: 51
      family: cartesian
      figures:
        static_capacity_kg: 20.882592
        track_travel_m: 1.033877
        track_bound_s: 2.271434
        loaded_track_bound_s: 2.601549
        guess_payload_kg: 0.0
        selection_payload_kg: 12.615564
        selection_iterations: 189
        selection_wall_s: 15.130233
    - file: puma_07.yaml
      model: models/puma_track.urdf.xacro
      candidate: 55
      family: cartesian
      figures:
        static_capacity_kg: 8.680322
        track_travel_m: 0.892812
        track_bound_s: 2.041235
        loaded_track_bound_s: 2.279241
        guess_payload_kg: 0.0
        selection_payload_kg: 7.399161
        selection_iterations: 117
        selection_wall_s: 8.675629
    - file: puma_08.yaml
      model: models/puma_track.urdf.xacro
      candidate: 63
      family: cartesian
      figures:
        static_capacity_kg: 13.574643
        track_travel_m: 0.8297
        track_bound_s: 1.98754
        loaded_track_bound_s: 2.296442
        guess_payload_kg: 0.0
        selection_payload_kg: 5.835534
        selection_iterations: 164
        selection_wall_s: 13.071624
    - file: puma_09.yaml
      model: models/puma_track.urdf.xacro
      candidate: 65
      family: cartesian
      figures:
        static_capacity_kg: 15.031019
        track_travel_m: 1.095923
        track_bound_s: 2.227067
        loaded_track_bound_s: 2.622138
        guess_payload_kg: 0.0
        selection_payload_kg: 10.840461
        selection_iterations: 119
        selection_wall_s: 10.482461
    - file: puma_10.yaml
      model: models/puma_track.urdf.xacro
      candidate: 81
      family: cartesian
      figures:
        static_capacity_kg: 24.57723
        track_travel_m: 0.978685
        track_bound_s: 2.131708
        loaded_track_bound_s: 2.614667
        guess_payload_kg: 0.0
        selection_payload_kg: 9.297111
        selection_iterations: 131
        selection_wall_s: 10.061252
    - file: puma_11.yaml
      model: models/puma_track.urdf.xacro
      candidate: 87
      family: cartesian
      figures:
        static_capacity_kg: 26.947812
        track_travel_m: 1.099952
        track_bound_s: 2.344995
        loaded_track_bound_s: 2.79888
        guess_payload_kg: 0.0
        selection_payload_kg: 23.429682
        selection_iterations: 181
        selection_wall_s: 13.906521
    - file: puma_12.yaml
      model: models/puma_track.urdf.xacro
      candidate: 97
      family: cartesian
      figures:
        static_capacity_kg: 19.668102
        track_travel_m: 0.854535
        track_bound_s: 2.056883
        loaded_track_bound_s: 2.337294
        guess_payload_kg: 0.0
        selection_payload_kg: 8.599521
        selection_iterations: 212
        selection_wall_s: 14.74239
  ur5:
    model: models/ur5_track.urdf.xacro
    examined: 38
    tasks:
    - file: ur5_01.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 1
      family: cartesian
      figures:
        static_capacity_kg: 39.363064
        track_travel_m: 1.230941
        track_bound_s: 0.904364
        loaded_track_bound_s: 1.095525
        guess_payload_kg: 0.0
        selection_payload_kg: 24.383448
        selection_iterations: 61
        selection_wall_s: 4.850385
    - file: ur5_02.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 9
      family: cartesian
      figures:
        static_capacity_kg: 18.017757
        track_travel_m: 1.114801
        track_bound_s: 0.774007
        loaded_track_bound_s: 0.75672
        guess_payload_kg: 0.0
        selection_payload_kg: 11.748852
        selection_iterations: 104
        selection_wall_s: 9.995816
    - file: ur5_03.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 11
      family: cartesian
      figures:
        static_capacity_kg: 1659.013661
        track_travel_m: 0.932283
        track_bound_s: 0.723745
        loaded_track_bound_s: 2.888784
        guess_payload_kg: 0.0
        selection_payload_kg: 33.290733
        selection_iterations: 145
        selection_wall_s: 15.805964
    - file: ur5_04.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 19
      family: cartesian
      figures:
        static_capacity_kg: 67.170769
        track_travel_m: 1.241277
        track_bound_s: 0.879502
        loaded_track_bound_s: 1.175236
        guess_payload_kg: 0.0
        selection_payload_kg: 22.094171
        selection_iterations: 108
        selection_wall_s: 9.295151
    - file: ur5_05.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 21
      family: cartesian
      figures:
        static_capacity_kg: 17.053069
        track_travel_m: 1.212417
        track_bound_s: 0.879871
        loaded_track_bound_s: 0.957052
        guess_payload_kg: 0.0
        selection_payload_kg: 9.689036
        selection_iterations: 16
        selection_wall_s: 1.518996
    - file: ur5_06.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 25
      family: cartesian
      figures:
        static_capacity_kg: 15.95423
        track_travel_m: 0.961922
        track_bound_s: 0.75876
        loaded_track_bound_s: 0.889432
        guess_payload_kg: 0.0
        selection_payload_kg: 7.61133
        selection_iterations: 23
        selection_wall_s: 2.233853
    - file: ur5_07.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 27
      family: cartesian
      figures:
        static_capacity_kg: 21.116786
        track_travel_m: 0.712272
        track_bound_s: 0.677387
        loaded_track_bound_s: 0.900117
        guess_payload_kg: 0.0
        selection_payload_kg: 18.628285
        selection_iterations: 9
        selection_wall_s: 1.033635
    - file: ur5_08.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 29
      family: cartesian
      figures:
        static_capacity_kg: 25.038334
        track_travel_m: 1.193877
        track_bound_s: 0.831379
        loaded_track_bound_s: 0.950088
        guess_payload_kg: 0.0
        selection_payload_kg: 21.382526
        selection_iterations: 35
        selection_wall_s: 3.469397
    - file: ur5_09.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 30
      family: joints
      figures:
        static_capacity_kg: 29.575557
        track_travel_m: 0.992
        track_bound_s: 0.765145
        loaded_track_bound_s: 0.993868
        guess_payload_kg: 0.0
        selection_payload_kg: 14.515948
        selection_iterations: 37
        selection_wall_s: 9.580606
    - file: ur5_10.yaml
      model: models/ur5_track.urdf.xacro
      candidate: 37
      family: cartesian
      figures:
        static_capacity_kg: 45.99612
        track_travel_m: 1.370099
        track_bound_s: 0.993797
        loaded_track_bound_s: 1.434326
        guess_payload_kg: 0.0
        selection_payload_kg: 35.796721
        selection_iterations: 45
        selection_wall_s: 4.105219
