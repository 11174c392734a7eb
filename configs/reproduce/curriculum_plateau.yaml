# Table I, the curriculum ablation (Fig. 9) and Fig. 2's sweep at prior-plateau's budget, three seeds
# every row (issue 22), on the demo streets. CL-VO's cascade is the committed prior, frozen (its
# features cached; about 6 min a run here, two at a time): with GA-CL, the relative loss alone, GA-CL's
# stages reversed and the bounded loss from the start (Fig. 9's rows), and the first stage alone at
# alpha 0, 0.25, 0.5, 0.75 and 1 (Fig. 2). Tiny DeepVO from random weights with the relative loss and
# with GA-CL (Table I's DeepVO and DeepVO + GA-CL; about 12 min a run). CL-VO (GA-CL) and DeepVO (GA-CL)
# repeat prior-plateau's rows with its seeds, which says how far one run moves between sessions.
#   clvo reproduce --plan configs/reproduce/curriculum_plateau.yaml --prepare, then --print-commands
name: curriculum-plateau
description: >
  The curriculum at a plateau on the demo streets (train 00-03, validation 04-05, test 06-07), three
  seeds every row: tiny CL-VO with its cascade the committed FlowNet2-CSS prior, frozen, trained with
  GA-CL (alpha 1, 0.5, 0.1), with the relative loss alone (alpha 1 in every stage), with GA-CL's
  stages reversed and with the bounded loss (w = 2, alpha = 0.5) from the start (Fig. 9's rows); the
  first stage alone at five alphas (Fig. 2); tiny DeepVO from random weights with the relative loss
  alone and with GA-CL (Table I's DeepVO and DeepVO + GA-CL). Stages of up to 30 epochs of 100
  sub-trajectories per street, a stage ending after 10 epochs without a better validation loss.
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
  - {name: CL-VO (GA-CL), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true], curve: GA-CL}
  - {name: CL-VO (relative only), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=relative],
     curve: relative only}
  - {name: CL-VO (anti-curriculum), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=anti],
     group: ablation, curve: anti-curriculum}
  - {name: CL-VO (bounded from the start), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=bounded],
     group: ablation, curve: "bounded (w=2, alpha=0.5)"}
  - {name: DeepVO, config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: "CL-VO first stage, alpha=0.0", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.0]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=0.25", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.25]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=0.5", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.5]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=0.75", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.75]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=1.0", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[1.0]"], group: alpha-sweep}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: [CL-VO (GA-CL), DeepVO]
factors:
  - {factor: "GA-CL over the relative loss alone", with: CL-VO (GA-CL), without: CL-VO (relative only)}
  - {factor: "GA-CL's order (easy to hard) over its reverse", with: CL-VO (GA-CL), without: CL-VO (anti-curriculum)}
  - {factor: "GA-CL over the bounded loss from the start", with: CL-VO (GA-CL), without: CL-VO (bounded from the start)}
  - {factor: "GA-CL over the relative loss alone (DeepVO)", with: DeepVO (GA-CL), without: DeepVO}
  - {factor: "the cascade and its frozen prior over DeepVO from random weights (the relative loss both)", with: CL-VO (relative only),
     without: DeepVO}
  - {factor: "the cascade and its frozen prior over DeepVO from random weights (GA-CL both)", with: CL-VO (GA-CL), without: DeepVO (GA-CL)}
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: [CL-VO (GA-CL), CL-VO (relative only), CL-VO (anti-curriculum), CL-VO (bounded from the start)]
    note: "The prior plan's validation streets 04-05 (docs/results/prior3: first made on its test streets 06-07, docs/results/prior2): best validation t_err of each run at half its budget, two seeds, frozen 4.83 and 3.65 %, fine-tuned 14.37 and 21.77 %."
