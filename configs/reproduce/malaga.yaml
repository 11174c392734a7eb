# The paper's generalisation test (Fig. 7): trained on real KITTI 00-10, run without fine-tuning on
# Malaga urban extracts 03, 04 and 09, compared with GPS (there is no ground truth) and with the
# stereo baseline. First convert each extract (cropped to KITTI's aspect, as the paper does):
#   clvo convert --from malaga malaga-urban-dataset-extract-03 --out data/malaga-kitti --sequence 03
#   (and 04, 09), then
#   clvo reproduce --plan configs/reproduce/malaga.yaml --data data/kitti --test-data data/malaga-kitti
name: malaga
description: >
  CL-VO and DeepVO trained on real KITTI sequences 00-10 (validation from the last tenth of each),
  tested on Malaga urban extracts 03, 04 and 09 without fine-tuning; every estimate aligned onto the
  GPS track (Sim(3)) and its distance to GPS measured, beside the VISO2-M-like and VISO2-S-like
  baselines on the same frames.
data:
  root: data/kitti
  real: true
  train: ["00", "01", "02", "03", "04", "05", "06", "07", "08", "09", "10"]
  val: []
  val_from_train: 0.1
  test: ["03", "04", "09"]
  test_root: data/malaga-kitti
table: gps
seeds: [0, 1, 2]
budget:
  epochs: 200
  overrides: [data.per_sequence=10]
methods:
  - {name: CL-VO (GA-CL), config: configs/clvo_kitti.yaml}
  - {name: DeepVO, config: configs/deepvo_kitti.yaml, overrides: [curriculum=relative]}
  - {name: VISO2-M-like, kind: mono, group: classical}
  - {name: VISO2-S-like, kind: stereo, group: classical}
compare: [CL-VO (GA-CL), DeepVO]
# Settings chosen by comparing results, and the data each was chosen on (the report lists them and says
# where one touched the test data).
choices:
  - what: VISO2-M-like's metric scale (from the road's pixels, the best alignment 15 % below standing still, a backward translation taken forwards)
    chosen: road
    among: [a plane fitted to triangulated tracks, the road with the pitch fitted, the road with pitch and step fitted, contrast floors 2 / 15 / 30 %]
    data: ../shared/data/kitti_mini
    sequences: ["01"]
    methods: [VISO2-M-like]
    note: "Also on rendered replays of KITTI 00 01 02 08 09's first 160 poses (benchmarks/mono_real.py); a first look at clip 06's frames chose nothing."
  - what: VISO2-M-like's road ahead (a second pass takes the road 6-14 m ahead from the first pass's path, a slope and a bend fitted, and keeps per frame whichever of it and the plane aligns the road's pixels better)
    chosen: the path's slope and bend, or the plane, per frame
    among: [the plane alone, the plane's nearest rows only, the path point by point (within 10 / 2 cm a metre), the path's slope and bend alone, the path point by point or the plane, the plane wherever the fit leaves its bounds]
    data: ../shared/data/kitti_mini
    sequences: ["01"]
    methods: [VISO2-M-like]
    note: "Also on rendered replays of KITTI 00 01 02 09's first 160 poses and ten windows of 00 01 02 08 09 (benchmarks/mono_real.py --windows); README, 'The road ahead'."
  - what: VISO2-M-like's slow start (wait for rotation-free parallax, gate the scale by acceleration, seed the scale history from agreeing scales)
    chosen: these three
    among: [the earlier speed gate alone]
    data: KITTI 07's first 300 poses, replayed by clvo synth at 192x640
    sequences: ["07"]
    methods: [VISO2-M-like]
    on_test: false
    note: "Checked afterwards on replays of 00 and 05, the car motion and the demo streets; then on KITTI's training motion alone (benchmarks/mono_slow_start.py: 14 road replays of 00 01 02 08 09 at 384x1216, the first 160 poses and two windows of each): the acceleration allowance changes nothing there, and the parallax wait moves the mean ATE after Sim(3) from 0.515 m (off) to 0.526 (on), better on 4, worse on 6, the same on 4. The training data supports it neither way: the choice still rests on 07."
