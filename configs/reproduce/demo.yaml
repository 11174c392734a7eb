# make demo: the paper's main rows on rendered streets, small enough for two CPU cores in about
# ten minutes (clvo reproduce --plan configs/reproduce/demo.yaml --out runs/demo).
name: demo
description: >
  The demo: tiny CL-VO (its cascade started from the committed FlowNet2-CSS prior), tiny DeepVO
  with and without the curriculum, and the two classical baselines, on eight rendered streets of
  250 frames (train 00-03, validation 04-05, test 06-07), one seed, a budget of minutes. It shows
  every piece of the experiment working; it is far too small to rank the methods.
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["06", "07"]
  synth: {preset: demo, seed: 0, stereo: true}
seeds: [0]
budget:
  epochs: 2
  overrides: [data.per_sequence=25]
methods:
  - {name: CL-VO (GA-CL), config: configs/clvo_demo.yaml, curve: GA-CL}
  - {name: DeepVO, config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: VISO2-S-like, kind: stereo, group: classical}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: [CL-VO (GA-CL), DeepVO]
