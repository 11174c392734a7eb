# The synthetic plan's comparison trained to a plateau and like for like (issue 22): the kitti-like
# streets, KITTI's sequence lengths and the paper's split, at curriculum-plateau's budget (up to 30
# epochs a stage, a stage ending after 10 epochs without a better validation loss) and 80
# sub-trajectories a training sequence, three seeds every row. CL-VO and DeepVO each with GA-CL and
# with the relative loss alone, CL-VO's curriculum ablation (Fig. 9), and DeepVO with its encoder a
# tiny FlowNet2-S pretrained on the CL-VO prior's own pairs, frozen as CL-VO's cascade is and
# fine-tuned, so the report can say whether the prior, the cascade or the curriculum carries the
# gain, and Fig. 2's sweep (the first stage alone at five alphas). CL-VO with its cascade fine-tuned
# or from scratch (2-3 h a run on one core here) is left to a GPU.
#   the commands of configs/flownets_tiny_synth.yaml (runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar), then
#   clvo reproduce --plan configs/reproduce/synthetic_plateau.yaml --prepare, then --print-commands
name: synthetic-plateau
description: >
  Rendered kitti-like streets with KITTI's sequence lengths and the paper's split (train 00 01 02
  08 09, validation from the last tenth of each, test 03-07 and 10); tiny CL-VO with its cascade
  the committed tiny FlowNet2-CSS prior, frozen, with GA-CL, the relative loss alone, the
  anti-curriculum and the bounded loss from the start, and with GA-CL keeping one optimizer and
  learning-rate schedule across its stages; tiny DeepVO from random weights with GA-CL
  and with the relative loss alone; and tiny DeepVO (GA-CL) with its encoder a tiny FlowNet2-S
  pretrained on the prior's pairs, frozen and fine-tuned; CL-VO's first stage alone at alpha 0,
  0.25, 0.5, 0.75 and 1 (Fig. 2); stages of up to 30 epochs of 80 random
  sub-trajectories per training sequence, a stage ending after 10 epochs without a better
  validation loss; three seeds every row.
data:
  root: runs/synth-kitti-like
  train: ["00", "01", "02", "08", "09"]
  val: []
  val_from_train: 0.1
  test: ["03", "04", "05", "06", "07", "10"]
  synth: {preset: kitti-like, seed: 0, stereo: true, size: 128x384}
seeds: [0, 1, 2]
budget:
  epochs: 30
  overrides: [data.per_sequence=80, curriculum.patience=10]
methods:
  - {name: CL-VO (GA-CL), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true], curve: GA-CL}
  - {name: CL-VO (relative only), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=relative],
     curve: relative only}
  - {name: CL-VO (anti-curriculum), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=anti],
     group: ablation, curve: anti-curriculum}
  - {name: CL-VO (bounded from the start), config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, curriculum=bounded],
     group: ablation, curve: "bounded (w=2, alpha=0.5)"}
  - {name: "CL-VO (GA-CL, one optimizer across stages)", config: configs/clvo_demo.yaml,
     overrides: [model.freeze_flow=true, curriculum.fresh_optimizer=false], curve: GA-CL}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: DeepVO (relative only), config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO from a FlowNet-S prior (frozen encoder), config: configs/deepvo_demo.yaml,
     overrides: [flownet_s=runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar, model.freeze_flow=true]}
  - {name: DeepVO from a FlowNet-S prior (fine-tuned), config: configs/deepvo_demo.yaml,
     overrides: [flownet_s=runs/flownets_tiny/FlowNet2-S_checkpoint.pth.tar]}
  - {name: "CL-VO first stage, alpha=0.0", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.0]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=0.25", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.25]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=0.5", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.5]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=0.75", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[0.75]"], group: alpha-sweep}
  - {name: "CL-VO first stage, alpha=1.0", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true, "curriculum.alphas=[1.0]"], group: alpha-sweep}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: VISO2-S-like, kind: stereo, group: classical}
  - {name: ORB-SLAM3 (mono), kind: orbslam3, group: classical}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: [CL-VO (GA-CL), DeepVO (relative only)]  # the paper's Table I: CL-VO against DeepVO as published
# Settings chosen by comparing results, and the data each was chosen on (the report lists them and says
# where one touched the test data).
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: [CL-VO (GA-CL), CL-VO (relative only), CL-VO (anti-curriculum), CL-VO (bounded from the start),
              "CL-VO first stage, alpha=0.0", "CL-VO first stage, alpha=0.25", "CL-VO first stage, alpha=0.5",
              "CL-VO first stage, alpha=0.75", "CL-VO first stage, alpha=1.0"]
    note: "Redone on the prior plan's validation streets 04-05; it was first made on its test streets 06-07 (docs/results/prior2). Best validation t_err of each run at prior2's budget (clvo reproduce --plan configs/reproduce/prior.yaml --budget 0.5 --seeds 2, the two rows only): frozen 4.83 and 3.65 %, fine-tuned 14.37 and 21.77 %; frozen also trains about ten times faster there (its cascade's features cached). The same choice, so no row reran; the committed demo and synthetic reports were made while this record named 06-07."
  - what: VISO2-M-like's metric scale (from the road's pixels, the best alignment 15 % below standing still, a backward translation taken forwards)
    chosen: road
    among: [a plane fitted to triangulated tracks, the road with the pitch fitted, the road with pitch and step fitted, contrast floors 2 / 15 / 30 %]
    data: ../shared/data/kitti_mini
    sequences: ["01"]
    methods: [VISO2-M-like]
    note: "Also on rendered replays of KITTI 00 01 02 08 09's first 160 poses (benchmarks/mono_real.py); a first look at clip 06's frames chose nothing."
  - what: VISO2-M-like's slow start (wait for rotation-free parallax, gate the scale by acceleration, seed the scale history from agreeing scales)
    chosen: these three
    among: [the earlier speed gate alone]
    data: KITTI 07's first 300 poses, replayed by clvo synth at 192x640
    sequences: ["07"]
    methods: [VISO2-M-like]
    on_test: false
    note: "Checked afterwards on replays of 00 and 05, the car motion and the demo streets; then on KITTI's training motion alone (benchmarks/mono_slow_start.py: 14 road replays of 00 01 02 08 09 at 384x1216, the first 160 poses and two windows of each): the acceleration allowance changes nothing there, and the parallax wait moves the mean ATE after Sim(3) from 0.515 m (off) to 0.526 (on), better on 4, worse on 6, the same on 4. The training data supports it neither way: the choice still rests on 07."
# Pairs of rows that differ in one thing: the report weighs each.
factors:
  - {factor: "a fresh Adam and learning-rate schedule at each stage (CL-VO, GA-CL)", with: CL-VO (GA-CL),
     without: "CL-VO (GA-CL, one optimizer across stages)"}
  - {factor: "GA-CL (CL-VO)", with: CL-VO (GA-CL), without: CL-VO (relative only)}
  - {factor: "GA-CL (DeepVO)", with: DeepVO (GA-CL), without: DeepVO (relative only)}
  - {factor: "flow pretraining of DeepVO's encoder on the prior's pairs (frozen)", with: DeepVO from a FlowNet-S prior (frozen encoder),
     without: DeepVO (GA-CL)}
  - {factor: "flow pretraining of DeepVO's encoder on the prior's pairs (fine-tuned)", with: DeepVO from a FlowNet-S prior (fine-tuned),
     without: DeepVO (GA-CL)}
  - {factor: "freezing DeepVO's flow-pretrained encoder", with: DeepVO from a FlowNet-S prior (frozen encoder),
     without: DeepVO from a FlowNet-S prior (fine-tuned)}
  - {factor: "the cascade over DeepVO's CNN, both flow-pretrained and frozen", with: CL-VO (GA-CL),
     without: DeepVO from a FlowNet-S prior (frozen encoder)}
  - {factor: "the cascade and its prior over DeepVO from random weights (both GA-CL)", with: CL-VO (GA-CL), without: DeepVO (GA-CL)}
  - {factor: "the cascade and its prior over DeepVO from random weights (both relative only)", with: CL-VO (relative only),
     without: DeepVO (relative only)}
