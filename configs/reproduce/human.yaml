# The paper's human-motion experiment (Fig. 8) on rendered walks:
#   clvo reproduce --plan configs/reproduce/human.yaml [--seeds K] [--budget F]
# renders eight helmet-camera walks at 30 Hz into runs/human/data/rendered and keeps every 6th
# frame; on real mocap data, convert it first (clvo convert --from mocap ... --every 6) and pass --data.
name: human
description: >
  Rendered helmet-camera walks through corridors (30 Hz, head bob, the sweeping yaw of an
  inspection walk, pauses, a hand now and then in view), every 6th frame kept as in the paper;
  tiny CL-VO (cascade from the committed flow prior, frozen) and tiny DeepVO; the rotation
  weight zeta of Eq. 6 chosen on the validation walk (CL-VO 1, DeepVO 10, DeepVO (GA-CL) 100; the paper's 0.001 for
  its human-motion data leaves rotation out of the loss on poses in metres and radians), 40 epochs a
  curriculum stage; train 00-04, validation 05, test 06-07.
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
  epochs: 40
  overrides: []
methods:
  - {name: "CL-VO (GA-CL, frozen flow prior)", config: configs/clvo_human_tiny.yaml, overrides: [model.freeze_flow=true, checkpoint_rule=final-stage]}
  - {name: DeepVO, config: configs/deepvo_human_tiny.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_human_tiny.yaml, overrides: [checkpoint_rule=final-stage, loss.zeta=100]}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: ["CL-VO (GA-CL, frozen flow prior)", DeepVO]
factors:
  - {factor: "GA-CL for DeepVO", with: DeepVO (GA-CL), without: DeepVO}
  - {factor: "CL-VO's cascade from the frozen flow prior over DeepVO's CNN learned on the walks (both GA-CL, each its own zeta)",
     with: "CL-VO (GA-CL, frozen flow prior)", without: DeepVO (GA-CL)}
# best.ckpt: the walks are shorter than the devkit's segments, so validation is the loss itself, whose
# scale changes with alpha from stage to stage; the GA-CL rows therefore keep the best checkpoint of
# their last stage (checkpoint_rule=final-stage), or they would be tested as alpha = 1 models.
# Settings chosen by comparing results, and the data each was chosen on (the report lists them and says
# where one touched the test data).
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: ["CL-VO (GA-CL, frozen flow prior)"]
    note: "On the prior plan's validation streets 04-05 (first made on its test streets 06-07, docs/results/prior2): best validation t_err of each run at half its budget, two seeds, frozen 4.83 and 3.65 %, fine-tuned 14.37 and 21.77 %; the walks' own data chose nothing here."
  - what: the rotation weight zeta of Eq. 6 (the paper's 0.001 for its walks)
    chosen: CL-VO 1, DeepVO 10, DeepVO (GA-CL) 100
    among: ["0.001", "1", "10", "100"]
    data: runs/human/data
    sequences: ["05"]
    methods: ["CL-VO (GA-CL, frozen flow prior)", DeepVO, DeepVO (GA-CL)]
    note: "benchmarks/human_zeta_validation.py --epochs 20, seed 0, each row's best checkpoint over all stages (CL-VO's from its alpha = 1 stage: the sweep predates the final-stage rule below) run on the validation walk 05, ATE without alignment m (RPE deg/frame): CL-VO 15.84 (4.48), 9.76 (2.18), 14.55 (2.17), 11.75 (2.10); DeepVO 14.56 (6.76), 12.85 (2.41), 8.50 (2.55), 9.44 (2.53) for zeta 0.001, 1, 10, 100. DeepVO (GA-CL), with its own sweep (--rows deepvo-gacl --rule final-stage, 20 epochs, seed 0, as the plan tests it): 24.59 (6.67), 14.02 (2.95), 10.60 (2.55), 6.00 (3.04) for 0.001, 1, 10, 100, so 100 (it took DeepVO's 10 until its rows were retrained). Checked with CL-VO's final-stage checkpoints (--rule final-stage), as the plan tests it: 38.24 (3.95), 11.89 (2.28), 22.78 (2.23), 15.61 (2.00); zeta = 1 again. The sweep's budget, 20 epochs a stage (5 before): at 5, ATE on 05 was CL-VO 23.06, 10.48, 19.18, 20.75 and DeepVO 23.37, 29.44, 22.59, 18.74."
  - what: the budget, 40 epochs a curriculum stage
    chosen: "40"
    among: ["5", "20"]
    data: runs/human/data
    sequences: ["05"]
    methods: ["CL-VO (GA-CL, frozen flow prior)", DeepVO, DeepVO (GA-CL)]
    note: "benchmarks/human_zeta_validation.py --rows deepvo --zetas 10 --epochs 40, seed 0: DeepVO's ATE on the validation walk 05 5.09 m at 40 a stage, 8.50 at 20; its validation loss stops falling at about epoch 100 (best at 106; means over ten epochs 0.474, 0.455, 0.456 from epoch 91). At 20, DeepVO's best epoch was the last on two seeds of three; CL-VO's last stage peaked within its first six epochs, so CL-VO takes the common budget without a check of its own."
