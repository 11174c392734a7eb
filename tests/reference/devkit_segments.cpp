// An independent C++ re-statement of the KITTI odometry devkit's evaluation (evaluate_odometry.cpp),
// used by tests/test_kitti_devkit.py to check clvo's float32 emulation against real C++ float
// arithmetic. Same types as the devkit: poses and matrix products in double, path distances,
// errors, ratios and sums in float, a linear scan for the last frame of a segment.
// Usage: devkit_segments GT_FILE EST_FILE [GT_FILE EST_FILE ...]
// Prints one line per segment "first r_err t_err len speed" (%.9g), then "stats t_err r_err".
#include <cmath>
#include <cstdio>
#include <vector>

typedef std::vector<std::vector<double>> Mat;

static Mat eye4() {
  Mat m(4, std::vector<double>(4, 0.0));
  for (int i = 0; i < 4; i++) m[i][i] = 1.0;
  return m;
}

static Mat mul(const Mat &a, const Mat &b) {
  Mat c(4, std::vector<double>(4, 0.0));
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) {
      double s = 0.0;
      for (int k = 0; k < 4; k++) s += a[i][k] * b[k][j];
      c[i][j] = s;
    }
  return c;
}

// Gauss-Jordan elimination with partial pivoting.
static Mat inv(Mat a) {
  Mat b = eye4();
  for (int c = 0; c < 4; c++) {
    int p = c;
    for (int r = c + 1; r < 4; r++)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    std::swap(a[p], a[c]);
    std::swap(b[p], b[c]);
    double d = a[c][c];
    for (int j = 0; j < 4; j++) { a[c][j] /= d; b[c][j] /= d; }
    for (int r = 0; r < 4; r++) {
      if (r == c) continue;
      double f = a[r][c];
      for (int j = 0; j < 4; j++) { a[r][j] -= f * a[c][j]; b[r][j] -= f * b[c][j]; }
    }
  }
  return b;
}

static std::vector<Mat> load(const char *path) {
  std::vector<Mat> poses;
  FILE *fp = std::fopen(path, "r");
  if (!fp) return poses;
  while (true) {
    Mat P = eye4();
    int n = std::fscanf(fp, "%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &P[0][0], &P[0][1], &P[0][2],
                        &P[0][3], &P[1][0], &P[1][1], &P[1][2], &P[1][3], &P[2][0], &P[2][1], &P[2][2], &P[2][3]);
    if (n != 12) break;
    poses.push_back(P);
  }
  std::fclose(fp);
  return poses;
}

struct Err { int first; float r_err, t_err, len, speed; };

int main(int argc, char **argv) {
  const float lengths[] = {100, 200, 300, 400, 500, 600, 700, 800};
  std::vector<Err> all;
  for (int a = 1; a + 1 < argc; a += 2) {
    std::vector<Mat> gt = load(argv[a]), est = load(argv[a + 1]);
    if (gt.size() != est.size() || gt.empty()) { std::fprintf(stderr, "pose counts differ\n"); return 1; }
    std::vector<float> dist(1, 0.0f);
    for (size_t i = 1; i < gt.size(); i++) {
      float dx = gt[i - 1][0][3] - gt[i][0][3];
      float dy = gt[i - 1][1][3] - gt[i][1][3];
      float dz = gt[i - 1][2][3] - gt[i][2][3];
      dist.push_back(dist[i - 1] + std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    for (size_t first = 0; first < gt.size(); first += 10) {
      for (float len : lengths) {
        int last = -1;
        for (size_t i = first; i < dist.size(); i++)
          if (dist[i] > dist[first] + len) { last = (int)i; break; }
        if (last == -1) continue;
        Mat dg = mul(inv(gt[first]), gt[last]);
        Mat de = mul(inv(est[first]), est[last]);
        Mat e = mul(inv(de), dg);
        float ea = e[0][0], eb = e[1][1], ec = e[2][2];
        float d = 0.5 * (ea + eb + ec - 1.0);
        float r = std::acos(std::max(std::min(d, 1.0f), -1.0f));
        float tx = e[0][3], ty = e[1][3], tz = e[2][3];
        float t = std::sqrt(tx * tx + ty * ty + tz * tz);
        float num_frames = (float)(last - (int)first + 1);
        float speed = len / (0.1 * num_frames);
        all.push_back({(int)first, r / len, t / len, len, speed});
      }
    }
  }
  float t_sum = 0, r_sum = 0;
  for (const Err &e : all) {
    std::printf("%d %.9g %.9g %.9g %.9g\n", e.first, e.r_err, e.t_err, e.len, e.speed);
    t_sum += e.t_err;
    r_sum += e.r_err;
  }
  float num = all.size();
  std::printf("stats %.9g %.9g\n", t_sum / num, r_sum / num);
  return 0;
}
