#include "sim/simulation.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>

#include "core/error.hpp"
#include "core/geodesy/enu_frame.hpp"
#include "core/rig.hpp"
#include "core/staged_folder.hpp"
#include "rosmsg/bag_writer.hpp"
#include "sim/gnss_stage.hpp"
#include "sim/jpeg.hpp"
#include "sim/scenario_world.hpp"
#include "sim/timeline.hpp"

namespace livgo::sim {

const std::vector<std::pair<std::string, std::string>>& builtin_presets();   // generated
const std::vector<std::pair<std::string, std::string>>& platform_presets();  // generated

void ScenarioOptions::bind(ConfigSection& s) {
  s.field("world", world, "campus, urban, uav or open");
  s.field("duration_s", duration_s);
  s.field("seed", seed);
  s.field("latitude_deg", latitude_deg);
  s.field("longitude_deg", longitude_deg);
  s.field("height_m", height_m);
  s.field("start_utc", start_utc);
  s.field("gnss_time_offset_s", gnss_time_offset_s);
  s.field("clock_drift_ppm", clock_drift_ppm);
  s.field("leap_seconds", leap_seconds);
  s.field("imu", imu);
  s.field("lidar", lidar);
  s.field("camera", camera);
  s.field("gnss", gnss);
  s.field("illumination", illumination, "[start_s, end_s, level] triples");
  s.field("jpeg_quality", jpeg_quality);
  s.field("groundtruth_rate_hz", groundtruth_rate_hz);
  s.field("weak_geometry_share", weak_geometry_share,
          "timeline lidar_degenerate below this share of returns pinning the weakest direction");
}

void ExtrinsicsOptions::bind(ConfigSection& s) {
  s.field("imu_T_lidar", imu_T_lidar);
  s.field("imu_T_camera", imu_T_camera);
  s.field("lever_arm", lever_arm, "GNSS antenna in the IMU frame, m");
}

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : builtin_presets()) names.push_back(name);
  return names;
}

const std::string& preset_text(const std::string& name) {
  for (const auto& [preset, text] : builtin_presets())
    if (preset == name) return text;
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown scenario '" + name + "' (built-in scenarios: " + known + ")");
}

SimulationOptions load_simulation_options(const std::string& preset, const std::string& file,
                                          const std::vector<std::string>& overrides) {
  Config config = !file.empty()     ? Config::load_file(file)
                  : !preset.empty() ? Config::from_string(preset_text(preset),
                                                          "config/sim/" + preset + ".yaml")
                                    : Config();
  for (const auto& o : overrides) config.apply_override(o);
  SimulationOptions options;
  options.for_each_section([&](const char* name, auto& section) { config.read(name, section); });
  // scenario.yaml of an earlier run carries these beside its options: reusable as a config.
  config.ignore_section("truth");
  config.ignore_section("timeline");
  config.check_all_sections_read();
  const auto& sc = options.scenario;
  const std::string where = file.empty() ? "scenario" : file;
  if (sc.duration_s <= 0) throw Error(where + ": scenario.duration_s must be positive");
  if (!Time::parse_iso(sc.start_utc))
    throw Error(where + ": scenario.start_utc '" + sc.start_utc + "' is not an ISO UTC time");
  if (sc.illumination.size() % 3 != 0)
    throw Error(where + ": scenario.illumination needs [start_s, end_s, level] triples");
  return options;
}

namespace {

Eigen::Isometry3d to_isometry(const Eigen::Matrix4d& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = m.block<3, 3>(0, 0);
  T.translation() = m.block<3, 1>(0, 3);
  return T;
}

Eigen::Isometry3d body_pose(const KinematicState& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R;
  T.translation() = s.p;
  return T;
}

// Illumination factor at t: 1 outside the configured segments, ramps of 2 s at their ends.
double illumination_at(const std::vector<double>& segments, double t) {
  double level = 1.0;
  for (size_t i = 0; i + 2 < segments.size(); i += 3) {
    const double a = segments[i], b = segments[i + 1], l = segments[i + 2];
    const double ramp = 2.0;
    double w = 0.0;
    if (t >= a && t <= b) w = std::min({1.0, (t - a) / ramp, (b - t) / ramp});
    level = std::min(level, 1.0 + w * (l - 1.0));
  }
  return level;
}

// The recorder's clock: what bag stamps say for scenario time t (UTC-like Unix ns).
struct Clocks {
  Time start_gpst;
  double offset_s, drift, leap_s;
  Time gpst(double t) const { return start_gpst.add_seconds(t); }
  std::int64_t bag_unix_ns(double t) const {
    const Time recorder = gpst(t).add_seconds(-(offset_s + drift * t) - leap_s);
    return recorder.ns() + Time::kGpsEpochUnixSeconds * Time::kNsPerSecond;
  }
};

void write_groundtruth_line(std::FILE* f, Time t, const KinematicState& s) {
  const Eigen::Quaterniond q(s.R);
  std::fprintf(f, "%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", static_cast<double>(t.ns()) * 1e-9,
               s.p.x(), s.p.y(), s.p.z(), q.x(), q.y(), q.z(), q.w());
}

double seconds(Time t) { return static_cast<double>(t.ns()) * 1e-9; }

// Error of a standalone receiver fix: first-order Gauss-Markov, 1.5 m horizontal and 3 m
// vertical (1 sigma), 30 s correlation time.
class FixNoise {
 public:
  explicit FixNoise(std::uint64_t seed) : rng_(seed) {}
  Eigen::Vector3d step(double dt) {
    const Eigen::Vector3d sigma(1.5, 1.5, 3.0);
    if (first_) {  // start in the stationary distribution
      for (int k = 0; k < 3; ++k) error_[k] = sigma[k] * normal_(rng_);
      first_ = false;
      return error_;
    }
    const double phi = std::exp(-dt / 30.0);
    for (int k = 0; k < 3; ++k)
      error_[k] = phi * error_[k] + sigma[k] * std::sqrt(1.0 - phi * phi) * normal_(rng_);
    return error_;
  }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d error_ = Eigen::Vector3d::Zero();
  bool first_ = true;
};

// A small CSV writer for the truth files: a header line, then rows of numbers.
class CsvFile {
 public:
  CsvFile(const std::string& path, const char* header) : path_(path), f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw Error(path + ": cannot write");
    std::fprintf(f_, "%s\n", header);
  }
  ~CsvFile() {
    if (f_) std::fclose(f_);
  }
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  void row(std::initializer_list<double> values) {
    bool first = true;
    for (double v : values) {
      std::fprintf(f_, first ? "%.15g" : ",%.15g", v);
      first = false;
    }
    std::fputc('\n', f_);
  }
  void line(const std::string& text) { std::fprintf(f_, "%s\n", text.c_str()); }
  void close() {
    if (f_ && std::fclose(f_) != 0) throw Error(path_ + ": write failed");
    f_ = nullptr;
  }

 private:
  std::string path_;
  std::FILE* f_;
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw Error(path + ": cannot write");
}

RigOptions rig_for(const SimulationOptions& o) {
  RigOptions rig;
  if (o.lidar.pattern == LidarPattern::spinning) {
    rig.topics.lidar = "/velodyne_points";
    rig.topics.lidar_type = LidarMessageType::pointcloud2;
  }
  rig.time.bag_to_gps_s = o.scenario.leap_seconds;  // the leap only: the offset is for DTW
  rig.imu.gyro_noise = o.imu.gyro_noise;  // datasheet values, not the hidden biases
  rig.imu.accel_noise = o.imu.accel_noise;
  rig.imu.gyro_bias_walk = o.imu.gyro_bias_walk;
  rig.imu.accel_bias_walk = o.imu.accel_bias_walk;
  rig.imu.accel_unit = AccelUnit::mps2;
  rig.lidar.imu_T_lidar = o.extrinsics.imu_T_lidar;
  rig.lidar.blind_m = o.lidar.min_range_m;
  rig.camera.imu_T_camera = o.extrinsics.imu_T_camera;
  rig.camera.width = o.camera.width;
  rig.camera.height = o.camera.height;
  rig.camera.fx = o.camera.fx;
  rig.camera.fy = o.camera.fy;
  rig.camera.cx = o.camera.cx;
  rig.camera.cy = o.camera.cy;
  // A tape-measure guess (to 10 cm) of the lever arm; the alignment has to refine it.
  rig.gnss.lever_arm_guess = (o.extrinsics.lever_arm * 10.0).array().round() / 10.0;
  return rig;
}

// Estimator settings a user picks for the platform (README "LIO accuracy"): config/presets/
// compiled in. Fixed-wing flights (uav.yaml: ground 75-150 m away, where 0.5 m voxels hold a
// point or two per scan), handheld rigs (handheld.yaml: indoor corridors without GNSS) and
// ground vehicles (vehicle.yaml: the run smoothed backwards).
std::string platform_preset_yaml(MotionStyle style) {
  const char* name = nullptr;
  const char* platform = nullptr;
  switch (style) {
    case MotionStyle::fixed_wing: name = "uav"; platform = "fixed-wing flight"; break;
    case MotionStyle::handheld: name = "handheld"; platform = "handheld rig"; break;
    case MotionStyle::vehicle: name = "vehicle"; platform = "ground vehicle"; break;
    case MotionStyle::stationary: return "";
  }
  if (!name) return "";
  for (const auto& [preset, text] : platform_presets()) {
    if (preset == name) {
      return std::string("\n# config/presets/") + name + ".yaml, for a " + platform + ":\n" +
             text;
    }
  }
  return "";
}

std::string timeline_yaml(const std::vector<TimelineInterval>& timeline, const Clocks& clocks,
                          const SimulationOptions& o, const ImuTruthSample& first_imu) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "gnss_time_offset_s" << YAML::Value << o.scenario.gnss_time_offset_s;
  out << YAML::Key << "clock_drift_ppm" << YAML::Value << o.scenario.clock_drift_ppm;
  out << YAML::Key << "start_gpst_s" << YAML::Value
      << static_cast<double>(clocks.start_gpst.ns()) * 1e-9;
  out << YAML::Key << "lever_arm" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << o.extrinsics.lever_arm.x() << o.extrinsics.lever_arm.y() << o.extrinsics.lever_arm.z()
      << YAML::EndSeq;
  out << YAML::Key << "initial_gyro_bias" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << first_imu.gyro_bias.x() << first_imu.gyro_bias.y() << first_imu.gyro_bias.z()
      << YAML::EndSeq;
  out << YAML::Key << "initial_accel_bias" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << first_imu.accel_bias.x() << first_imu.accel_bias.y() << first_imu.accel_bias.z()
      << YAML::EndSeq;
  out << YAML::EndMap;
  out << YAML::Key << "timeline" << YAML::Value << YAML::BeginSeq;
  for (const auto& i : timeline) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "event" << YAML::Value << i.event
        << YAML::Key << "start_s" << YAML::Value << i.start_s << YAML::Key << "end_s"
        << YAML::Value << i.end_s << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

SimulationSummary simulate(const SimulationOptions& input, const std::string& output_dir,
                           bool replace_existing, Progress& progress, const CancelToken& cancel) {
  const auto wall_start = std::chrono::steady_clock::now();
  SimulationOptions o = input;
  const ScenarioOptions& sc = o.scenario;
  const auto seed = static_cast<std::uint64_t>(sc.seed);

  progress.begin_stage("building world", 0.0, 0.02);
  ScenarioWorld scene = build_scenario_world(sc.world, static_cast<unsigned>(sc.seed));
  if (o.trajectory.waypoints.empty()) {  // the world's route
    for (const auto& w : scene.route) {
      o.trajectory.waypoints.insert(o.trajectory.waypoints.end(), {w.x(), w.y(), w.z()});
    }
    o.trajectory.waypoint_dim = 3;
    o.trajectory.loop = scene.route_is_loop;
  }
  o.trajectory.duration_s = sc.duration_s;
  // Short runs (tests, quick looks) keep some motion: the still phases and ramps shrink.
  o.trajectory.static_start_s = std::min(o.trajectory.static_start_s, 0.25 * sc.duration_s);
  o.trajectory.static_end_s = std::min(o.trajectory.static_end_s, 0.1 * sc.duration_s);
  o.trajectory.accel_time_s = std::min(o.trajectory.accel_time_s, 0.25 * sc.duration_s);
  const auto trajectory = make_path_trajectory(o.trajectory);
  const geo::EnuFrame enu(geo::Geodetic{sc.latitude_deg, sc.longitude_deg, sc.height_m});
  const Clocks clocks{*Time::parse_iso(sc.start_utc), sc.gnss_time_offset_s,
                      sc.clock_drift_ppm * 1e-6, sc.leap_seconds};
  const Eigen::Isometry3d I_T_L = to_isometry(o.extrinsics.imu_T_lidar);
  const Eigen::Isometry3d I_T_C = to_isometry(o.extrinsics.imu_T_camera);

  StagedFolder out(output_dir, replace_existing);
  const RigOptions rig = rig_for(o);
  rosmsg::BagWriter bag(out.file("log.bag"), rosmsg::BagCompression::lz4);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> gt_file(
      std::fopen(out.file("groundtruth.tum").c_str(), "w"), &std::fclose);
  std::FILE* gt = gt_file.get();
  if (!gt) throw Error(out.file("groundtruth.tum") + ": cannot write");
  std::fprintf(gt, "# livgo enu origin: %.9f %.9f %.4f\n", sc.latitude_deg, sc.longitude_deg,
               sc.height_m);
  std::fprintf(gt, "# time (GPS seconds since 1980-01-06) x y z qx qy qz qw: IMU in ENU\n");
  // Truth of the states the estimator carries besides the pose, for tests and evaluation.
  CsvFile imu_truth(out.file("truth_imu_bias.csv"),
                    "t_gpst_s,gyro_bias_x,gyro_bias_y,gyro_bias_z,accel_bias_x,accel_bias_y,"
                    "accel_bias_z");
  CsvFile camera_truth(out.file("truth_camera.csv"), "t_gpst_s,exposure_ms,illumination");
  // Per scan, what its surfaces constrain (ScanGeometry): the timeline's weak-geometry flag.
  CsvFile lidar_geometry_truth(out.file("truth_lidar_geometry.csv"),
                               "t_gpst_s,returns,weakest_share,weakest_x,weakest_y,weakest_z");
  CsvFile clock_truth(out.file("truth_gnss_clock.csv"),
                      "t_gpst_s,receiver_clock_bias_s,receiver_clock_drift_sps,satellites,nlos");
  // Which satellites were NLOS, so that rejection can be scored per satellite.
  CsvFile nlos_truth(out.file("truth_gnss_nlos.csv"), "t_gpst_s,satellite,extra_path_m");

  ImuSimulator imu(o.imu, seed * 7919 + 1, clocks.start_gpst);
  LidarSimulator lidar(o.lidar, seed * 7919 + 2);
  CameraSimulator camera(o.camera, seed * 7919 + 3);
  GnssStage gnss(o.gnss, scene, enu, clocks.start_gpst, sc.duration_s, o.extrinsics.lever_arm,
                 seed * 7919 + 4);
  if (sc.gnss) gnss.write_navigation_messages(bag, rig.topics, clocks.bag_unix_ns(0.0));

  FixNoise fix_noise(seed * 7919 + 5);
  TimelineBuilder timeline;
  SimulationSummary summary;
  summary.output_dir = output_dir;
  const double imu_dt = 1.0 / o.imu.rate_hz;
  const long long imu_ticks = static_cast<long long>(std::floor(sc.duration_s / imu_dt));
  const int gt_every = std::max(1, static_cast<int>(std::lround(o.imu.rate_hz / sc.groundtruth_rate_hz)));
  double next_scan = 0.0, next_frame = 0.0, next_gnss = 0.0, next_flags = 0.0;
  ImuTruthSample first_imu;

  progress.begin_stage("simulating", 0.02, 0.95);
  for (long long k = 0; k <= imu_ticks; ++k) {
    const double t = k * imu_dt;
    const KinematicState state = trajectory->at(t);

    if (sc.lidar && next_scan + lidar.period() <= t + 1e-9) {
      const double t0 = next_scan;
      ScanGeometry geometry;
      const LidarScan scan = lidar.scan(
          t0, clocks.gpst(t0), [&](double tau) { return body_pose(trajectory->at(tau)) * I_T_L; },
          scene.world, &geometry);
      const ScanGeometry::Weakest weakest = geometry.weakest();
      lidar_geometry_truth.row({seconds(clocks.gpst(t0)), double(geometry.returns), weakest.share,
                                weakest.direction.x(), weakest.direction.y(),
                                weakest.direction.z()});
      timeline.sample("lidar_degenerate", t0, weakest.share < sc.weak_geometry_share);
      if (o.lidar.pattern == LidarPattern::spinning)
        bag.write_pointcloud2(rig.topics.lidar, scan, clocks.bag_unix_ns(t0));
      else
        bag.write_livox(rig.topics.lidar, scan, clocks.bag_unix_ns(t0));
      ++summary.lidar_scans;
      summary.lidar_points += scan.points.size();
      next_scan += lidar.period();
    }
    if (sc.camera && next_frame <= t + 1e-9) {
      CameraFrameTruth truth;
      const double light = illumination_at(sc.illumination, next_frame);
      const KinematicState cam_state = trajectory->at(next_frame);
      const Image image = camera.render(body_pose(cam_state) * I_T_C, light,
                                        clocks.gpst(next_frame), scene.world, &truth);
      bag.write_compressed_image(rig.topics.camera, encode_jpeg(image, sc.jpeg_quality),
                                 clocks.bag_unix_ns(next_frame));
      camera_truth.row({seconds(clocks.gpst(next_frame)), truth.exposure_ms, truth.illumination});
      ++summary.images;
      next_frame += camera.period();
    }
    if (sc.gnss && next_gnss <= t + 1e-9) {
      const KinematicState g = trajectory->at(next_gnss);
      const GnssStage::EpochResult epoch = gnss.epoch(next_gnss, g);
      if (epoch.written) {
        bag.write_gnss_meas(rig.topics.gnss_meas, epoch.epoch,
                            clocks.bag_unix_ns(next_gnss) + 30'000'000 /* 30 ms latency */);
        // The receiver's own fix, as ublox_driver publishes it: metre-level and correlated
        // (never the truth, which the estimator must not see), absent without 4 satellites.
        if (epoch.tracked_satellites >= 4) {
          const Eigen::Vector3d fix_error = fix_noise.step(1.0 / o.gnss.rate_hz);
          const geo::Geodetic lla =
              enu.to_geodetic(g.p + g.R * o.extrinsics.lever_arm + fix_error);
          bag.write_navsatfix(rig.topics.gnss_fix, lla.latitude_deg, lla.longitude_deg,
                              lla.height_m, clocks.bag_unix_ns(next_gnss) + 30'000'000);
        }
        ++summary.gnss_epochs;
      }
      for (const auto& [sat, extra] : epoch.nlos) {
        char text[96];
        std::snprintf(text, sizeof text, "%.15g,%s,%.4f", seconds(clocks.gpst(next_gnss)),
                      sat.to_string().c_str(), extra);
        nlos_truth.line(text);
      }
      clock_truth.row({seconds(clocks.gpst(next_gnss)), epoch.receiver_clock_bias_s,
                       epoch.receiver_clock_drift_sps, double(epoch.tracked_satellites),
                       double(epoch.nlos_satellites)});
      timeline.sample("gnss_outage", next_gnss, epoch.tracked_satellites < 4);
      timeline.sample("gnss_nlos", next_gnss, epoch.nlos_satellites > 0);
      timeline.sample("gnss_multipath", next_gnss, epoch.multipath_satellites > 0);
      next_gnss += 1.0 / o.gnss.rate_hz;
    }
    if (sc.imu) {
      const ImuTruthSample sample = imu.measure(state);
      if (k == 0) first_imu = sample;
      if (k % 20 == 0) {  // 10 Hz is plenty for random walks
        imu_truth.row({seconds(clocks.gpst(t)), sample.gyro_bias.x(), sample.gyro_bias.y(),
                       sample.gyro_bias.z(), sample.accel_bias.x(), sample.accel_bias.y(),
                       sample.accel_bias.z()});
      }
      bag.write_imu(rig.topics.imu, sample.sample, clocks.bag_unix_ns(t));
      ++summary.imu_samples;
    }
    if (k % gt_every == 0) write_groundtruth_line(gt, clocks.gpst(t), state);
    if (t >= next_flags) {  // 10 Hz region/illumination flags for the timeline
      const double light = illumination_at(sc.illumination, t);
      bool corridor = false, canyon = false, trees = false;
      for (const auto& r : scene.regions) {
        const bool in = r.contains(state.p);
        corridor |= in && r.label == "corridor";
        canyon |= in && r.label == "canyon";
        trees |= in && r.label == "trees";
      }
      timeline.sample("corridor", t, corridor);
      timeline.sample("street_canyon", t, canyon);
      timeline.sample("tree_cover", t, trees);
      timeline.sample("textureless", t, corridor);
      timeline.sample("dark", t, light < 0.3);
      timeline.sample("illumination_change", t, light < 0.97 && light >= 0.3);
      timeline.sample("static", t, state.v.norm() < 1e-3);
      next_flags += 0.1;
    }
    if (k % 200 == 0) {
      cancel.throw_if_cancelled();
      progress.report(t / sc.duration_s);
    }
  }
  if (std::fclose(gt_file.release()) != 0)
    throw Error(out.file("groundtruth.tum") + ": write failed");
  imu_truth.close();
  camera_truth.close();
  lidar_geometry_truth.close();
  clock_truth.close();
  nlos_truth.close();
  bag.close();

  progress.begin_stage("writing RINEX and descriptions", 0.95, 1.0);
  if (sc.gnss) gnss.write_rinex(out.file("gnss.obs"), out.file("gnss.nav"));
  ConfigWriter scenario_writer;
  o.for_each_section([&](const char* name, auto& section) { scenario_writer.add(name, section); });
  write_text(out.file("scenario.yaml"),
             "# Simulated by `livgo simulate`: the options that made this log (reusable with\n"
             "# --config), the hidden truth and the timeline of events (scenario seconds).\n" +
                 scenario_writer.yaml() +
                 timeline_yaml(timeline.finish(sc.duration_s), clocks, o, first_imu));
  ConfigWriter livgo_writer;
  RigOptions rig_out = rig;
  livgo_writer.add("rig", rig_out);
  write_text(out.file("livgo.yaml"),
             "# Configuration for `livgo map` on this log, as a user would write it from the\n"
             "# sensors' datasheets and calibration (no simulator truth in it).\n" +
                 livgo_writer.yaml() + platform_preset_yaml(o.trajectory.style));
  out.commit();
  progress.finish();
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace livgo::sim
