# Issue 10's question as a plan: does the flow prior help tiny CL-VO, fine-tuned or frozen, and
# does CL-VO beat DeepVO, under one budget and three seeds on the demo streets; and DeepVO started
# from flow pretraining on the same pairs as the prior (a FlowNet2-S, DeepVO's encoder), so that the
# cascade is compared with DeepVO's CNN like for like:
#   the commands of configs/flownets_tiny_synth.yaml (runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar), then
#   clvo reproduce --plan configs/reproduce/prior.yaml [--budget F]
name: prior
description: >
  Tiny CL-VO with its cascade started from the committed FlowNet2-CSS prior (fine-tuned, or
  frozen so that only the LSTMs and the head learn), tiny CL-VO from scratch and tiny DeepVO,
  each with GA-CL, on the demo streets (train 00-03, validation 04-05, test 06-07), at the demo
  configs' budget (10 epochs per stage, 100 sub-trajectories per street per epoch); and tiny DeepVO
  with its encoder started from a tiny FlowNet2-S pretrained on the prior's pairs with the prior's
  first-stage budget (configs/flownets_tiny_synth.yaml), fine-tuned or frozen as CL-VO's cascade.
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
  - {name: DeepVO from a FlowNet-S prior (fine-tuned), config: configs/deepvo_demo.yaml,
     overrides: [flownet_s=runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar]}
  - {name: DeepVO from a FlowNet-S prior (frozen encoder), config: configs/deepvo_demo.yaml,
     overrides: [flownet_s=runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar, model.freeze_flow=true]}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: [CL-VO from the prior (fine-tuned), DeepVO (GA-CL)]
# Pairs of rows that differ in one thing: the report weighs each (prior, cascade, freezing).
factors:
  - {factor: "the flow prior (CL-VO, cascade frozen)", with: CL-VO from the prior (frozen flow), without: CL-VO from scratch}
  - {factor: "flow pretraining of DeepVO's encoder on the prior's pairs (frozen)", with: DeepVO from a FlowNet-S prior (frozen encoder),
     without: DeepVO (GA-CL)}
  - {factor: "flow pretraining of DeepVO's encoder on the prior's pairs (fine-tuned)", with: DeepVO from a FlowNet-S prior (fine-tuned),
     without: DeepVO (GA-CL)}
  - {factor: "the cascade over DeepVO's CNN, both flow-pretrained and frozen", with: CL-VO from the prior (frozen flow),
     without: DeepVO from a FlowNet-S prior (frozen encoder)}
  - {factor: "the cascade over DeepVO's CNN, both flow-pretrained and fine-tuned", with: CL-VO from the prior (fine-tuned),
     without: DeepVO from a FlowNet-S prior (fine-tuned)}
  - {factor: "the cascade over DeepVO's CNN, both from scratch", with: CL-VO from scratch, without: DeepVO (GA-CL)}
  - {factor: "freezing CL-VO's prior", with: CL-VO from the prior (frozen flow), without: CL-VO from the prior (fine-tuned)}
