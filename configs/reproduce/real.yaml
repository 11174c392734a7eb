# Real frames, trained on renders only: tiny CL-VO trained on clvo's randomized streets (every
# sequence its own look, camera and sensor), tested on the shared real KITTI clips (06 a town,
# 01 a highway; ../shared/data/kitti_mini) that no run trained, validated or chose a setting on.
#   clvo synth --preset randomized --seed 1000 --sequences 00-23 --out runs/synth-rand   (or let the plan render it)
#   clvo reproduce --plan configs/reproduce/real.yaml --out runs/real-plan
name: real
description: >
  Models trained on rendered data only (clvo synth --preset randomized, seed 1000: train 00-19,
  validation 20-21), tested on real KITTI frames: the shared clips of sequences 06 and 01, 51
  frames each. ATE after Sim(3), the path-length ratio before any alignment (the metric scale
  learned from renders), RPE; the training frames' mean motion (a straight line) as the floor
  every row must beat, and VISO2-M-like on the same frames. The shipped model
  (weights/clvo_tiny_synth.ckpt, the CL-VO row's weights in float16) runs as it is and after
  clvo adapt on each clip's own frames (no poses; the camera 1.65 m above the road, as KITTI's),
  three adaptation seeds.
data:
  root: runs/synth-rand
  train: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10", "11", "12", "13", "14", "15", "16", "17", "18", "19"]
  val: ["20", "21"]
  test: ["06", "01"]
  test_root: ../shared/data/kitti_mini
  synth: {preset: randomized, seed: 1000, stereo: false, sequences: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10", "11",
                                                                    "12", "13", "14", "15", "16", "17", "18", "19", "20", "21", "22", "23"]}
table: real
seeds: [0, 1, 2]
budget:
  epochs: 3
  overrides: [data.per_sequence=80]
methods:
  - {name: "CL-VO (GA-CL, frozen flow prior)", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true], curve: GA-CL, seeds: 1}
  - {name: shipped model, kind: checkpoint, checkpoint: weights/clvo_tiny_synth.ckpt}
  - {name: shipped model + clvo adapt, kind: adapted, checkpoint: weights/clvo_tiny_synth.ckpt, overrides: [camera_height=1.65]}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: ORB-SLAM3 (mono), kind: orbslam3, group: classical}
  - {name: mean motion, kind: mean-motion, group: reference}
