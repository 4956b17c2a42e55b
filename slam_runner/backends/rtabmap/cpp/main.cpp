// mogaslam-rtabmap-bridge: the real RTAB-Map 0.23 behind mogaslam's simulated robot.
//
// A Python process (slam_runner/backends/rtabmap/bridge.py) starts this program and talks to it over stdin/stdout
// in mogaslam's bridge protocol (../../cpp/bridge_protocol.h). Requests:
//
//   INIT   (1) text "Name<TAB>value" lines: RTAB-Map parameters (every name is checked against the library's
//              own table: an unknown name is an error, never silently ignored) plus the bridge's own options
//              "bridge/database" (a path, or empty for an in-memory database that is never written).
//   FRAME  (2) one 1 Hz keyframe: odometry pose and variance, pinhole camera, RGB (BGR8) and depth (uint16 mm)
//              images, the depthimage_to_laserscan scan as 2D points (a LiDAR's frame: 0 x 0 images, no camera,
//              its scan's points). Rtabmap::process runs on it; the local
//              occupancy grid of a new node goes to the global map cache exactly as rtabmap-reprocess -g2 does,
//              and the global grid is updated from the optimised poses (every frame, whether sent or not).
//              The reply carries the node id, that node's local-grid cell counts (the thesis's eta), every
//              optimised pose, the global occupancy grid if the frame asked for it, and RTAB-Map's statistics
//              as text with the bridge's own timings beside them (Bridge/*/ms).
//   MAP    (4) the global occupancy grid as it stands: what the explorer plans on, asked for when it plans
//              (every 3 s) instead of with every frame.
//   FINISH (3) true poses per node id and an output folder: writes map.pgm/map.yaml (map_server format) from the
//              optimised graph and reference.pgm/.yaml from the same local grids at the true poses, closes
//              Rtabmap (writing the database if one was named), and answers with the final graph and its
//              loop-closure links (from, to, type, transform x, y, yaw).
//
// `mogaslam-rtabmap-bridge --sessions` serves one run after another: each INIT makes a fresh Rtabmap, local-grid
// cache and global grid (nothing of a run survives its FINISH); without it the bridge exits after FINISH.
// stdout is the protocol channel: RTAB-Map's own console log is redirected to stderr at start-up.
// `mogaslam-rtabmap-bridge --parameters` prints every parameter name the library knows, with its default.

#include <rtabmap/core/Graph.h>
#include <rtabmap/core/LocalGrid.h>
#include <rtabmap/core/Parameters.h>
#include <rtabmap/core/Rtabmap.h>
#include <rtabmap/core/SensorData.h>
#include <rtabmap/core/Statistics.h>
#include <rtabmap/core/Version.h>
#include <rtabmap/core/global_map/OccupancyGrid.h>
#include <rtabmap/utilite/ULogger.h>

#include "bridge_protocol.h"

#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

using rtabmap::Transform;

namespace {

using bridge::Reader;
using bridge::Writer;

// Milliseconds since `start`, for the Bridge/*/ms timings a frame's statistics carry.
double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

// ---------------------------------------------------------------------------------------------------------
// Maps

void putPoses(Writer &w, const std::map<int, Transform> &poses) {
  w.put<int32_t>(static_cast<int32_t>(poses.size()));
  for (const auto &[id, pose] : poses) {
    w.put<int32_t>(id);
    w.put<double>(pose.x());
    w.put<double>(pose.y());
    w.put<double>(pose.theta());
  }
}

void putGrid(Writer &w, const rtabmap::OccupancyGrid &grid) {
  float xMin = 0, yMin = 0;
  cv::Mat map = grid.getMap(xMin, yMin);  // CV_8SC1: -1 unknown, 0 free, 100 occupied; row 0 = lowest y
  w.put<int32_t>(map.rows);
  w.put<int32_t>(map.cols);
  w.put<float>(xMin);
  w.put<float>(yMin);
  w.put<float>(grid.getCellSize());
  for (int r = 0; r < map.rows; ++r) w.raw(map.ptr<char>(r), map.cols);
}

// map_saver's rendering (free 254, occupied 0, unknown 205; top row = highest y) and its YAML.
void writeMapServer(const rtabmap::OccupancyGrid &grid, const std::string &directory, const std::string &stem) {
  float xMin = 0, yMin = 0;
  cv::Mat map = grid.getMap(xMin, yMin);
  if (map.empty()) throw std::runtime_error("the occupancy grid is empty: no local grid was added");
  std::ofstream pgm(directory + "/" + stem + ".pgm", std::ios::binary);
  pgm << "P5\n# CREATOR: mogaslam-rtabmap-bridge (RTAB-Map " << RTABMAP_VERSION << ") " << grid.getCellSize()
      << " m/pix\n" << map.cols << " " << map.rows << "\n255\n";
  for (int r = map.rows - 1; r >= 0; --r) {
    const char *row = map.ptr<char>(r);
    std::string line(map.cols, '\0');
    for (int c = 0; c < map.cols; ++c) line[c] = static_cast<char>(row[c] == 100 ? 0 : row[c] == 0 ? 254 : 205);
    pgm.write(line.data(), line.size());
  }
  std::ofstream yaml(directory + "/" + stem + ".yaml");
  yaml << "image: " << stem << ".pgm\nresolution: " << grid.getCellSize() << "\norigin: [" << xMin << ", " << yMin
       << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!pgm || !yaml) throw std::runtime_error("cannot write " + directory + "/" + stem + ".pgm/.yaml");
}

// ---------------------------------------------------------------------------------------------------------
// The session: one Rtabmap, its local-grid cache and global grid, from INIT to FINISH.

class Session {
 public:
  std::string init(const std::string &payload) {
    rtabmap::ParametersMap parameters;
    const rtabmap::ParametersMap &known = rtabmap::Parameters::getDefaultParameters();
    std::istringstream lines(payload);
    std::string line;
    while (std::getline(lines, line)) {
      if (line.empty()) continue;
      size_t tab = line.find('\t');
      if (tab == std::string::npos) throw std::runtime_error("INIT line without a tab: " + line);
      std::string name = line.substr(0, tab), value = line.substr(tab + 1);
      if (name == "bridge/database") {
        database_ = value;
      } else if (known.find(name) == known.end()) {
        throw std::runtime_error("unknown RTAB-Map " RTABMAP_VERSION " parameter: " + name);
      } else {
        parameters[name] = value;
      }
    }
    if (!database_.empty()) std::remove(database_.c_str());  // a fresh database every run
    // Every run starts from the generators' initial states, as in a fresh process: FLANN's kd-trees are shuffled
    // from rand() (mogaslam's patch) and OpenCV draws from theRNG().
    std::srand(1);
    cv::theRNG() = cv::RNG();
    rtabmap_.init(parameters, database_);
    grid_ = std::make_unique<rtabmap::OccupancyGrid>(&cache_, parameters);
    parameters_ = parameters;
    return std::string("RTAB-Map ") + RTABMAP_VERSION;
  }

  std::string frame(const std::string &payload) {
    Reader r(payload);
    const int32_t wantMap = r.get<int32_t>();
    const double stamp = r.get<double>();
    const double ox = r.get<double>(), oy = r.get<double>(), oyaw = r.get<double>();
    const double variance = r.get<double>();
    const double fx = r.get<double>(), fy = r.get<double>(), cx = r.get<double>(), cy = r.get<double>();
    const double camX = r.get<double>(), camY = r.get<double>(), camZ = r.get<double>();
    const int32_t width = r.get<int32_t>(), height = r.get<int32_t>();
    const int32_t beams = r.get<int32_t>();
    const double laserX = r.get<double>(), laserY = r.get<double>(), laserZ = r.get<double>();
    const float rangeMax = r.get<float>();
    const bool images = width > 0 || height > 0;  // 0 x 0: a LiDAR's frame, the scan alone
    if ((images && (width <= 0 || height <= 0)) || width > 4096 || height > 4096 || beams < 0 || beams > 100000)
      throw std::runtime_error("FRAME with impossible sizes");
    cv::Mat scan(1, beams, CV_32FC2);
    r.take(scan.data, sizeof(float) * 2 * beams);
    cv::Mat rgb, depth;
    rtabmap::CameraModel camera;  // none, as rtabmap_ros's node subscribed to a scan only makes its data
    if (images) {
      rgb.create(height, width, CV_8UC3);
      depth.create(height, width, CV_16UC1);
      r.take(rgb.data, rgb.total() * rgb.elemSize());
      r.take(depth.data, depth.total() * depth.elemSize());
      const Transform cameraPose = Transform(camX, camY, camZ, 0, 0, 0) * rtabmap::CameraModel::opticalRotation();
      camera = rtabmap::CameraModel(fx, fy, cx, cy, cameraPose, 0.0, cv::Size(width, height));
    }
    rtabmap::LaserScan laser(scan, beams, rangeMax, rtabmap::LaserScan::kXY,
                             Transform(laserX, laserY, laserZ, 0, 0, 0));
    rtabmap::SensorData data(laser, rgb, depth, camera, ++frames_, stamp);
    cv::Mat covariance = cv::Mat::eye(6, 6, CV_64FC1) * variance;
    auto started = std::chrono::steady_clock::now();
    const bool added = rtabmap_.process(data, Transform(ox, oy, 0, 0, 0, oyaw), covariance);
    const double processMs = msSince(started);

    int32_t obstacles = -1, empty = -1, ground = -1;
    started = std::chrono::steady_clock::now();
    addLocalGrid(obstacles, empty, ground);
    const double localGridMs = msSince(started);
    const std::map<int, Transform> &poses = rtabmap_.getLocalOptimizedPoses();
    started = std::chrono::steady_clock::now();
    grid_->update(poses);
    const double gridUpdateMs = msSince(started);

    started = std::chrono::steady_clock::now();
    Writer w;
    w.put<int32_t>(added ? 1 : 0);
    w.put<int32_t>(rtabmap_.getLastLocationId());
    w.put<int32_t>(obstacles);
    w.put<int32_t>(empty);
    w.put<int32_t>(ground);
    putPoses(w, poses);
    w.put<int32_t>(wantMap ? 1 : 0);
    if (wantMap) putGrid(w, *grid_);
    std::ostringstream timings;
    timings << "Bridge/Process/ms\t" << processMs << "\nBridge/LocalGrid/ms\t" << localGridMs
            << "\nBridge/GridUpdate/ms\t" << gridUpdateMs << "\nBridge/Reply/ms\t" << msSince(started) << '\n';
    std::string stats = statisticsText() + timings.str();
    w.put<uint64_t>(stats.size());
    w.raw(stats.data(), stats.size());
    return w.bytes();
  }

  // The global grid as the last frame left it.
  std::string globalGrid(const std::string &) const {
    Writer w;
    putGrid(w, *grid_);
    return w.bytes();
  }

  std::string finish(const std::string &payload) {
    Reader r(payload);
    const int32_t count = r.get<int32_t>();
    std::map<int, Transform> truth;
    for (int32_t i = 0; i < count; ++i) {
      const int32_t id = r.get<int32_t>();
      const double x = r.get<double>(), y = r.get<double>(), yaw = r.get<double>();
      truth[id] = Transform(x, y, 0, 0, 0, yaw);
    }
    const std::string directory = r.rest();

    std::map<int, Transform> poses;
    std::multimap<int, rtabmap::Link> links;
    rtabmap_.getGraph(poses, links, true, true);
    grid_->update(poses);
    writeMapServer(*grid_, directory, "map");
    std::map<int, Transform> truthOfNodes;
    for (const auto &[id, pose] : poses)
      if (truth.count(id) && cache_.localGrids().count(id)) truthOfNodes[id] = truth[id];
    rtabmap::OccupancyGrid reference(&cache_, parameters_);
    reference.update(truthOfNodes);
    writeMapServer(reference, directory, "reference");

    Writer w;
    putPoses(w, poses);
    int32_t closures = 0;
    for (const auto &[from, link] : links) closures += link.type() != rtabmap::Link::kNeighbor;
    w.put<int32_t>(closures);
    for (const auto &[from, link] : links) {
      if (link.type() == rtabmap::Link::kNeighbor) continue;
      w.put<int32_t>(link.from());
      w.put<int32_t>(link.to());
      w.put<int32_t>(static_cast<int32_t>(link.type()));
      w.put<double>(link.transform().x());
      w.put<double>(link.transform().y());
      w.put<double>(link.transform().theta());
    }
    rtabmap_.close(!database_.empty());
    return w.bytes();
  }

 private:
  // The local grid of the node just added, into the cache the global grid assembles (rtabmap-reprocess -g2).
  void addLocalGrid(int32_t &obstacles, int32_t &empty, int32_t &ground) {
    const rtabmap::Statistics &stats = rtabmap_.getStatistics();
    const rtabmap::SensorData &last = stats.getLastSignatureData().sensorData();
    const int id = stats.getLastSignatureData().id();
    if (id <= 0 || last.gridCellSize() <= 0.0f || cache_.localGrids().count(id)) return;
    cv::Mat groundCells, obstacleCells, emptyCells;
    last.uncompressDataConst(0, 0, 0, 0, &groundCells, &obstacleCells, &emptyCells);
    cache_.add(id, groundCells, obstacleCells, emptyCells, last.gridCellSize(), last.gridViewPoint());
    obstacles = obstacleCells.cols;
    empty = emptyCells.cols;
    ground = groundCells.cols;
  }

  std::string statisticsText() const {
    std::ostringstream text;
    for (const auto &[name, value] : rtabmap_.getStatistics().data()) text << name << '\t' << value << '\n';
    return text.str();
  }

  rtabmap::Rtabmap rtabmap_;
  rtabmap::LocalGridCache cache_;
  std::unique_ptr<rtabmap::OccupancyGrid> grid_;
  rtabmap::ParametersMap parameters_;
  std::string database_;
  int frames_ = 0;
};

}  // namespace

int main(int argc, char **argv) {
  if (argc == 2 && std::string(argv[1]) == "--parameters") {  // the library's own table: name<TAB>default
    for (const auto &[name, value] : rtabmap::Parameters::getDefaultParameters())
      printf("%s\t%s\n", name.c_str(), value.c_str());
    return 0;
  }
  const bool sessions = argc == 2 && std::string(argv[1]) == "--sessions";
  if (argc > 1 && !sessions) {
    fprintf(stderr, "usage: %s [--parameters | --sessions]  (speaks mogaslam's bridge protocol on stdin/stdout)\n",
            argv[0]);
    return 2;
  }
  ULogger::setType(ULogger::kTypeConsole);
  ULogger::setLevel(ULogger::kError);
  std::unique_ptr<Session> session;
  return bridge::serve(
      [&](const std::string &p) {
        session = std::make_unique<Session>();  // a fresh Rtabmap per run, also when the bridge serves many
        return session->init(p);
      },
      [&](const std::string &p) { return session->frame(p); },
      [&](const std::string &p) {
        std::string reply = session->finish(p);
        session.reset();  // an idle bridge holds no run's memory
        return reply;
      },
      uint64_t(1) << 30,
      [&](const std::string &p) { return session->globalGrid(p); }, sessions);
}
