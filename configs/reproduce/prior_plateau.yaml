# The like-for-like rows of configs/reproduce/prior.yaml trained until their validation loss stops
# falling (issue 22's "trained to a plateau"): up to 30 epochs a curriculum stage, a stage ending
# early once its validation loss has not improved for 10 epochs (the configs' patience, the
# paper's rule), three seeds. The rows whose cascade or encoder is trained (CL-VO fine-tuned and from
# scratch, 25-40 min a run at 5 epochs a stage here; DeepVO from the FlowNet-S prior fine-tuned, 6 min
# at 5 and about 36 at 30) are left to a longer session or a machine with a GPU.
#   the commands of configs/flownets_tiny_synth.yaml (runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar), then
#   clvo reproduce --plan configs/reproduce/prior_plateau.yaml
name: prior-plateau
description: >
  The like-for-like rows of the prior plan on the demo streets (train 00-03, validation 04-05,
  test 06-07), each trained until its validation loss stops falling: tiny CL-VO with its cascade
  the committed FlowNet2-CSS prior, frozen; tiny DeepVO from random weights; tiny DeepVO with its
  encoder a tiny FlowNet2-S pretrained on the prior's pairs (configs/flownets_tiny_synth.yaml),
  frozen; all with GA-CL, up to 30 epochs a stage of 100 sub-trajectories per street,
  a stage ending after 10 epochs without a better validation loss.
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["06", "07"]
  synth: {preset: demo, seed: 0, stereo: true}
seeds: [0, 1, 2]
budget:
  epochs: 30
  overrides: [data.per_sequence=100, curriculum.patience=10]
methods:
  - {name: CL-VO from the prior (frozen flow), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true]}
  - {name: DeepVO from a FlowNet-S prior (frozen encoder), config: configs/deepvo_demo.yaml,
     overrides: [flownet_s=runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar, model.freeze_flow=true]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: [CL-VO from the prior (frozen flow), DeepVO (GA-CL)]
factors:
  - {factor: "flow pretraining of DeepVO's encoder on the prior's pairs (frozen)", with: DeepVO from a FlowNet-S prior (frozen encoder),
     without: DeepVO (GA-CL)}
  - {factor: "the cascade over DeepVO's CNN, both flow-pretrained and frozen", with: CL-VO from the prior (frozen flow),
     without: DeepVO from a FlowNet-S prior (frozen encoder)}
  - {factor: "the cascade and its prior over DeepVO from random weights", with: CL-VO from the prior (frozen flow), without: DeepVO (GA-CL)}
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: [CL-VO from the prior (frozen flow)]
    note: "The prior plan's validation streets 04-05 (docs/results/prior3: first made on its test streets 06-07, docs/results/prior2): best validation t_err of each run at half its budget, two seeds, frozen 4.83 and 3.65 %, fine-tuned 14.37 and 21.77 %."
