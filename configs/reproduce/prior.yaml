# Issue 10's question as a plan: does the flow prior help tiny CL-VO, fine-tuned or frozen, and
# does CL-VO beat DeepVO, under one budget and three seeds on the demo streets:
#   clvo reproduce --plan configs/reproduce/prior.yaml [--budget F]
name: prior
description: >
  Tiny CL-VO with its cascade started from the committed FlowNet2-CSS prior (fine-tuned, or
  frozen so that only the LSTMs and the head learn), tiny CL-VO from scratch and tiny DeepVO,
  each with GA-CL, on the demo streets (train 00-03, validation 04-05, test 06-07), at the demo
  configs' budget (10 epochs per stage, 100 sub-trajectories per street per epoch).
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["06", "07"]
  synth: {preset: demo, seed: 0, stereo: true}
seeds: [0, 1, 2]
budget:
  epochs: 10
  overrides: [data.per_sequence=100]
methods:
  - {name: CL-VO from the prior (fine-tuned), config: configs/clvo_demo.yaml}
  - {name: CL-VO from the prior (frozen flow), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true]}
  - {name: CL-VO from scratch, config: configs/clvo_demo.yaml, overrides: ["flownet2_css="]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: [CL-VO from the prior (fine-tuned), DeepVO (GA-CL)]
