# The paper's Malaga test (Fig. 7) on rendered data, runnable without KITTI or Malaga:
#   clvo reproduce --plan configs/reproduce/malaga_rendered.yaml [--seeds K] [--budget F]
# trains on the demo streets (plain look; rendered into runs/demo/data when missing), renders three
# stereo streets of another look and camera at Malaga's 4:3 (384x512, half the extracts' 1024x768),
# writes each as a Malaga extract with 1 Hz GPS fixes (runs/malaga-rendered/data/extracts), and tests
# on what clvo convert --from malaga makes of them, cropped to KITTI's aspect as the paper does. Every
# row is compared with the GPS track only; the rendered truth stays in runs/malaga-rendered/data/rendered.
name: malaga-rendered
description: >
  Tiny CL-VO (cascade from the committed flow prior, frozen) and tiny DeepVO trained on the demo
  streets (train 00-03, validation 04-05, plain look, 10 epochs a curriculum stage of 100
  sub-trajectories a street), run without fine-tuning on three rendered Malaga extracts 03, 04 and 09
  (the randomized look: other materials, sky, exposure, camera focal length, height and pitch, grey
  or colour; 400 frames at 10 Hz, 384x512 cropped to KITTI's aspect), every estimate aligned onto the
  GPS track (Sim(3)) and its distance to GPS measured, beside VISO2-M-like and VISO2-S-like on the
  same frames. The GPS fixes are the rendered truth at 1 Hz with 1 m of independent noise per axis.
data:
  root: runs/demo/data
  train: ["00", "01", "02", "03"]
  val: ["04", "05"]
  test: ["03", "04", "09"]
  test_root: runs/malaga-rendered/data
  synth: {preset: demo, seed: 0, stereo: true}
  test_synth: {preset: randomized, seed: 7, stereo: true, frames: 400, size: 384x512, layout: malaga, gps_noise_m: 1.0,
               sequences: ["03", "04", "09"]}
table: gps
seeds: [0, 1, 2]
budget:
  epochs: 10
  overrides: [data.per_sequence=100]
methods:
  - {name: "CL-VO (GA-CL, frozen flow prior)", config: configs/clvo_demo.yaml, overrides: [model.freeze_flow=true]}
  - {name: DeepVO, config: configs/deepvo_demo.yaml, overrides: [curriculum=relative]}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: VISO2-S-like, kind: stereo, group: classical}
  - {name: mean motion, kind: mean-motion, group: reference}
compare: ["CL-VO (GA-CL, frozen flow prior)", DeepVO]
# Settings chosen by comparing results, and the data each was chosen on (the report lists them and says
# where one touched the test data). The budget is the prior plan's, chosen on nothing here.
choices:
  - what: CL-VO's cascade frozen (model.freeze_flow=true)
    chosen: frozen
    among: [fine-tuned]
    data: runs/demo/data
    sequences: ["04", "05"]
    methods: ["CL-VO (GA-CL, frozen flow prior)"]
    note: "On the prior plan's validation streets 04-05 (first made on its test streets 06-07, docs/results/prior2): best validation t_err of each run at half its budget, two seeds, frozen 4.83 and 3.65 %, fine-tuned 14.37 and 21.77 %; the rendered extracts chose nothing."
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
