# make demo: the paper's main rows on rendered streets, small enough for two CPU cores in about
# ten minutes including set-up (clvo reproduce --plan configs/reproduce/demo.yaml --out runs/demo).
name: demo
description: >
  The demo: tiny CL-VO (its cascade the committed FlowNet2-CSS prior, frozen so that it trains in
  CPU minutes), tiny DeepVO with and without the curriculum, the two classical baselines and the
  training set's mean motion, on eight rendered streets of 250 frames (train 00-03, validation
  04-05, test 06-07), one seed, 3 epochs per curriculum stage of 320 sub-trajectories. It shows
  every piece of the experiment working; one seed at this budget cannot rank the methods.
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["06", "07"]
  synth: {preset: demo, seed: 0, stereo: true}
seeds: [0]
budget:
  epochs: 3
  overrides: [data.per_sequence=80]
methods:
  - {name: "CL-VO (GA-CL, frozen flow prior)", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true], curve: GA-CL}
  - {name: DeepVO, config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}
  - {name: DeepVO (GA-CL), config: configs/deepvo_demo.yaml}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: VISO2-S-like, kind: stereo, group: classical}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: ["CL-VO (GA-CL, frozen flow prior)", DeepVO]
# Settings chosen by comparing results, and the data each was chosen on (the report lists them and says
# where one touched the test data).
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: ["CL-VO (GA-CL, frozen flow prior)"]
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
