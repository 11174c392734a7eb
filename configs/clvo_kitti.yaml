# CL-VO on KITTI odometry, the paper's settings (Sec. IV-D): train 00 01 02 08 09, test 03-07 and 10.
model:
  name: clvo
  size: full
data:
  root: data/kitti_odometry
  train: ["00", "01", "02", "08", "09"]
  val: []
  val_from_train: 0.1  # validation: the last tenth of each training sequence, never trained on
  test: ["03", "04", "05", "06", "07", "10"]  # the paper's test sequences, seen only by clvo eval / reproduce
  fit: resize  # KITTI's 1241x376, 1242x375 and 1226x370 stretched to the input; crop keeps pixels square (intrinsics in frames.json)
  per_sequence: 10
  min_len: 5
  max_len: 10
  batch_size: 4
loss:
  delta: 1.0
  zeta: 100.0
curriculum:
  preset: ga-cl
  window: 2
  max_epochs: 200
  patience: 10
lr: 0.001
# The cascade starts from FlowNet2-CSS: NVIDIA's FlowNet2-CSS_checkpoint.pth.tar (downloaded by
# you), or one made by clvo pretrain-flow --config configs/flownet2_full_synth.yaml.
flownet2_css: data/FlowNet2-CSS_checkpoint.pth.tar
out: runs/clvo_kitti
