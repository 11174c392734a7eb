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
