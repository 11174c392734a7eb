# The curriculum's share of CL-VO's gain (issue 22), trained to a plateau with three seeds: the
# paper's ablation (its Fig. 9: GA-CL, the relative loss alone, the stages reversed, the bounded
# loss from the start) on prior-plateau's streets and budget, CL-VO's cascade the committed prior,
# frozen (its features cached, 12-22 min a run here). GA-CL repeats prior-plateau's row with the same
# seeds, so the report also says how far the same run moves between two sessions of this machine.
# Fig. 2's sweep: the first stage alone at alpha 0, 0.25, 0.5, 0.75 and 1, three seeds each. Table I's
# DeepVO and DeepVO + GA-CL: tiny DeepVO from random weights with the relative loss alone and with GA-CL
# (the latter repeating prior-plateau's row).
#   clvo reproduce --plan configs/reproduce/curriculum_plateau.yaml --prepare, then --print-commands
name: curriculum-plateau
description: >
  CL-VO's curriculum ablation on the demo streets (train 00-03, validation 04-05, test 06-07): tiny
  CL-VO with its cascade the committed FlowNet2-CSS prior, frozen, trained with GA-CL (alpha 1, 0.5,
  0.1), with the relative loss alone (alpha 1 in every stage), with GA-CL's stages reversed, and with
  the bounded loss (w = 2, alpha = 0.5) from the start (three stages each), and Fig. 2's sweep of the
  first stage's alpha alone (one stage); tiny DeepVO from random weights with the relative loss alone and with GA-CL; stages of up to 30 epochs of 100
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
     curve: anti-curriculum}
  - {name: CL-VO (bounded from the start), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=bounded],
     curve: "bounded (w=2, alpha=0.5)"}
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
