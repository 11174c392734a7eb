# The paper's human-motion experiment (Fig. 8) on rendered walks:
#   clvo reproduce --plan configs/reproduce/human.yaml [--seeds K] [--budget F]
# renders eight helmet-camera walks at 30 Hz into runs/human/data/rendered and keeps every 6th
# frame; on real mocap data, convert it first (clvo convert --from mocap ... --every 6) and pass --data.
name: human
description: >
  Rendered helmet-camera walks through corridors (30 Hz, head bob, the sweeping yaw of an
  inspection walk, pauses, a hand now and then in view), every 6th frame kept as in the paper;
  tiny CL-VO (cascade from the committed flow prior, frozen) and tiny DeepVO with the paper's
  human-motion loss weights (delta 1, zeta 0.001); train 00-04, validation 05, test 06-07.
data:
  root: runs/human/data
  train: ["00", "01", "02", "03", "04"]
  val: ["05"]
  test: ["06", "07"]
  synth: {preset: walk, seed: 0, stereo: false, frames: 1800, size: 128x192, every: 6,
          sequences: ["00", "01", "02", "03", "04", "05", "06", "07"]}
table: path
seeds: [0, 1, 2]
budget:
  epochs: 5
  overrides: []
methods:
  - {name: "CL-VO (GA-CL, frozen flow prior)", config: configs/clvo_human_tiny.yaml, overrides: [model.freeze_flow=true]}
  - {name: DeepVO, config: configs/deepvo_human_tiny.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_human_tiny.yaml}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: ["CL-VO (GA-CL, frozen flow prior)", DeepVO]
# Settings chosen by comparing results, and the data each was chosen on (the report lists them and says
# where one touched the test data).
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["06", "07"]
    methods: ["CL-VO (GA-CL, frozen flow prior)"]
    note: "The prior plan's test streets: the frozen prior beat the fine-tuned one there at small budgets (docs/results/prior2), and trains three times faster."
