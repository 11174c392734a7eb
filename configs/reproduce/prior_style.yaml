# Issue 22's "CL-VO with a prior trained on another rendered style than the test streets'": does
# frozen-prior CL-VO's lead need flow pairs in the test streets' own look? Tiny CL-VO, cascade
# frozen, with the committed prior (pairs in the demo streets' plain look) or with a prior trained
# the same way on randomized looks only (configs/flownet2_tiny_rand_scratch.yaml), at the prior
# plan's budget as docs/results/prior3 ran it (5 epochs a stage; its CL-VO row, run again here) and
# seeds. (prior_plateau's 30 epochs a stage did not fit beside the prior's 27,000 steps in a session.)
#   the commands of configs/flownet2_tiny_rand_scratch.yaml
#   (runs/flownet2_tiny_rand_scratch/FlowNet2-CSS_checkpoint.pth.tar), then
#   clvo reproduce --plan configs/reproduce/prior_style.yaml
name: prior-style
description: >
  Tiny CL-VO with GA-CL on the demo streets (train 00-03, validation 04-05, test 06-07), its cascade
  frozen so that only the LSTMs and the head learn, started from one of two tiny FlowNet2-CSS priors
  trained with the same schedule on 7,980 pairs of the same four motion kinds: the committed prior
  (weights/flownet2css_tiny_synth.pth.tar, the plain look the demo streets are rendered in) or one
  whose pairs are all in randomized looks (sun, sky, materials, camera, sensor drawn per sequence,
  half of them grey). Up to 5 epochs a stage of 100 sub-trajectories per street (the prior plan's
  budget, at which docs/results/prior3 has this CL-VO row beside DeepVO's; docs/results/prior-plateau
  has both near their plateau).
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["06", "07"]
  synth: {preset: demo, seed: 0, stereo: true}
seeds: [0, 1, 2]
budget:
  epochs: 5
  overrides: [data.per_sequence=100]
methods:
  - {name: CL-VO from the prior (frozen flow), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true]}
  - {name: CL-VO from a randomized-look prior (frozen flow), config: configs/clvo_demo.yaml,
     overrides: [model.freeze_flow=true, flownet2_css=runs/flownet2_tiny_rand_scratch/FlowNet2-CSS_checkpoint.pth.tar]}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: []
factors:
  - {factor: "the prior's pairs in the test streets' own (plain) look rather than randomized looks", with: CL-VO from the prior (frozen flow),
     without: CL-VO from a randomized-look prior (frozen flow)}
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: [CL-VO from the prior (frozen flow), CL-VO from a randomized-look prior (frozen flow)]
    note: "As in prior_plateau: the prior plan's validation streets 04-05 (docs/results/prior3), best validation t_err of each run at half its budget, two seeds, frozen 4.83 and 3.65 %, fine-tuned 14.37 and 21.77 %."
