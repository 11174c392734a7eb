# make demo: the paper's main rows on rendered streets, small enough for two CPU cores in about
# ten minutes including set-up (clvo reproduce --plan configs/reproduce/demo.yaml --out runs/demo).
name: demo
description: >
  The demo: tiny CL-VO (its cascade the committed FlowNet2-CSS prior, frozen so that it trains in
  CPU minutes), tiny DeepVO with and without the curriculum, the two classical baselines and the
  training set's mean motion, on eight rendered streets of 250 frames (train 00-03, validation
  04-05, test 06-07), one seed, 3 epochs per curriculum stage of 320 sub-trajectories. It shows
  every piece of the experiment working; one seed at this budget cannot rank the methods.
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["06", "07"]
  synth: {preset: demo, seed: 0, stereo: true}
seeds: [0]
budget:
  epochs: 3
  overrides: [data.per_sequence=80]
methods:
  - {name: "CL-VO (GA-CL, frozen flow prior)", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true], curve: GA-CL}
  - {name: DeepVO, config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: VISO2-S-like, kind: stereo, group: classical}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: ["CL-VO (GA-CL, frozen flow prior)", DeepVO]
