// mogaslam-gmapping-bridge: real GMapping (openslam_gmapping's GridSlamProcessor) behind mogaslam's simulated
// robot, fed as ROS's slam_gmapping node feeds it, without ROS.
//
// A Python process (slam_runner/backends/gmapping/bridge.py) starts this program and talks to it over
// stdin/stdout in mogaslam's bridge protocol (../../cpp/bridge_protocol.h). Requests:
//
//   INIT   (1) text "name<TAB>value" lines: every GMapping parameter slam_gmapping reads (an unknown name is an
//              error, never silently ignored), plus the bridge's own "bridge/seed" (GMapping's random sampling,
//              drand48, is seeded with it), "bridge/beams", "bridge/angle_increment" (the scan: beams
//              counter-clockwise from −(beams−1)/2 increments, the laser at the middle) and "bridge/range_max".
//   SCAN   (2) one scan: stamp, the laser's odometry pose (x, y, yaw), whether the map is wanted, and the ranges
//              (a beam without a return as range_max, as slam_gmapping passes it). GridSlamProcessor::processScan
//              runs on it; the reply says whether it was processed and the best particle's pose, and carries the
//              best particle's map when asked (made as slam_gmapping's updateMap makes /map: the best particle's
//              trajectory re-registered with free space, cells above occ_thresh occupied).
//   FINISH (3) an output folder: writes map.pgm/map.yaml there (map_saver's format) from the best particle, and
//              answers with its trajectory (stamp, x, y, yaw per processed scan, oldest first).
//
// stdout is the protocol channel: what GMapping prints goes to stderr.

#include <gmapping/gridfastslam/gridslamprocessor.h>
#include <gmapping/scanmatcher/scanmatcher.h>
#include <gmapping/sensor/sensor_range/rangesensor.h>
#include <gmapping/sensor/sensor_odometry/odometrysensor.h>
#include <gmapping/utils/stat.h>

#include "bridge_protocol.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using bridge::Reader;
using bridge::Writer;

// slam_gmapping's parameters (gmapping/src/slam_gmapping.cpp), every one of which INIT must name.
const std::set<std::string> kParameters = {
    "maxUrange", "maxRange", "sigma", "kernelSize", "lstep", "astep", "iterations", "lsigma", "ogain",
    "lskip", "minimumScore", "srr", "srt", "str", "stt", "linearUpdate", "angularUpdate", "temporalUpdate",
    "resampleThreshold", "particles", "xmin", "ymin", "xmax", "ymax", "delta", "llsamplerange",
    "llsamplestep", "lasamplerange", "lasamplestep", "occ_thresh"};
const std::set<std::string> kBridgeOptions = {"bridge/seed", "bridge/beams", "bridge/angle_increment",
                                              "bridge/range_max"};

double number(const std::string &name, const std::string &text) {
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception &) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(value))
    throw std::runtime_error("parameter " + name + ": not a finite number: '" + text + "'");
  return value;
}

struct Grid {
  int width = 0, height = 0;
  double x_min = 0, y_min = 0, delta = 0;
  std::vector<int8_t> cells;  // row 0 at the lowest y (ROS order); -1 unknown, 0 free, 100 occupied
};

class Session {
 public:
  std::string init(const std::string &text) {
    std::map<std::string, double> p;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) {
      if (line.empty()) continue;
      const size_t tab = line.find('\t');
      if (tab == std::string::npos) throw std::runtime_error("INIT line without a tab: " + line);
      const std::string name = line.substr(0, tab);
      if (!kParameters.count(name) && !kBridgeOptions.count(name))
        throw std::runtime_error("unknown GMapping parameter: " + name);
      p[name] = number(name, line.substr(tab + 1));
    }
    for (const auto &name : kParameters)
      if (!p.count(name)) throw std::runtime_error("INIT must set every GMapping parameter; missing: " + name);
    for (const auto &name : kBridgeOptions)
      if (!p.count(name)) throw std::runtime_error("INIT must set " + name);
    params_ = p;
    beams_ = static_cast<unsigned>(p["bridge/beams"]);
    const double increment = p["bridge/angle_increment"];
    if (beams_ < 2 || beams_ > 100000 || !(increment > 0)) throw std::runtime_error("bad scan geometry");
    angles_.resize(beams_);
    for (unsigned i = 0; i < beams_; ++i) angles_[i] = (i - (beams_ - 1) / 2.0) * increment;
    maxRange_ = p["maxRange"];
    maxUrange_ = p["maxUrange"];
    laser_ = std::make_unique<GMapping::RangeSensor>("FLASER", beams_, increment, GMapping::OrientedPoint(0, 0, 0),
                                                     0.0, maxRange_);
    // RangeSensor spaces its beams from -span/2; slam_gmapping's angles, symmetric about the laser's axis, are
    // the ones both the processor and the map use (the same as here for an odd or an even count).
    odometry_ = std::make_unique<GMapping::OdometrySensor>("ODOM");
    GMapping::SensorMap sensors;
    sensors.insert(std::make_pair(laser_->getName(), laser_.get()));
    gsp_.setSensorMap(sensors);
    gsp_.setMatchingParameters(maxUrange_, maxRange_, p["sigma"], static_cast<int>(p["kernelSize"]), p["lstep"],
                               p["astep"], static_cast<int>(p["iterations"]), p["lsigma"], p["ogain"],
                               static_cast<int>(p["lskip"]));
    gsp_.setMotionModelParameters(p["srr"], p["srt"], p["str"], p["stt"]);
    gsp_.setUpdateDistances(p["linearUpdate"], p["angularUpdate"], p["resampleThreshold"]);
    gsp_.setUpdatePeriod(p["temporalUpdate"]);
    gsp_.setgenerateMap(false);
    particles_ = static_cast<unsigned>(p["particles"]);
    if (particles_ < 1 || particles_ > 10000) throw std::runtime_error("particles must be 1..10000");
    occThresh_ = p["occ_thresh"];
    seed_ = static_cast<unsigned long>(p["bridge/seed"]);
    return "openslam_gmapping 5105476edb12 (package 0.2.1)";
  }

  std::string scan(const std::string &payload) {
    Reader in(payload);
    const double stamp = in.get<double>();
    const double x = in.get<double>(), y = in.get<double>(), yaw = in.get<double>();
    const int32_t wantMap = in.get<int32_t>();
    const uint32_t count = in.get<uint32_t>();
    if (count != beams_) throw std::runtime_error("scan has " + std::to_string(count) + " beams, not " +
                                                  std::to_string(beams_));
    std::vector<double> ranges(count);
    for (auto &r : ranges) r = in.get<double>();
    const GMapping::OrientedPoint odom(x, y, yaw);
    if (!started_) {  // slam_gmapping's initMapper: the first odometry pose is the map's origin
      const auto &p = params_;
      gsp_.GridSlamProcessor::init(particles_, p.at("xmin"), p.at("ymin"), p.at("xmax"), p.at("ymax"),
                                   p.at("delta"), odom);
      gsp_.setllsamplerange(p.at("llsamplerange"));
      gsp_.setllsamplestep(p.at("llsamplestep"));
      gsp_.setlasamplerange(p.at("lasamplerange"));
      gsp_.setlasamplestep(p.at("lasamplestep"));
      gsp_.setminimumScore(p.at("minimumScore"));
      GMapping::sampleGaussian(1, seed_);  // seeds drand48: every random draw of the run follows from it
      started_ = true;
    }
    GMapping::RangeReading reading(count, ranges.data(), laser_.get(), stamp);
    reading.setPose(odom);
    const bool processed = gsp_.processScan(reading);
    const auto &best = gsp_.getParticles()[gsp_.getBestParticleIndex()];
    Writer out;
    out.put<int32_t>(processed ? 1 : 0);
    out.put<double>(best.pose.x);
    out.put<double>(best.pose.y);
    out.put<double>(best.pose.theta);
    out.put<int32_t>(wantMap ? 1 : 0);
    if (wantMap) appendGrid(out, bestMap());
    return out.bytes();
  }

  std::string finish(const std::string &payload) {
    Reader in(payload);
    const std::string folder = in.rest();
    if (!started_) throw std::runtime_error("FINISH before any scan");
    writeMap(bestMap(), folder);
    std::vector<const GMapping::GridSlamProcessor::TNode *> nodes;
    const auto &best = gsp_.getParticles()[gsp_.getBestParticleIndex()];
    for (const GMapping::GridSlamProcessor::TNode *n = best.node; n; n = n->parent)
      if (n->reading) nodes.push_back(n);
    Writer out;
    out.put<uint32_t>(static_cast<uint32_t>(nodes.size()));
    for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) {
      out.put<double>((*it)->reading->getTime());
      out.put<double>((*it)->pose.x);
      out.put<double>((*it)->pose.y);
      out.put<double>((*it)->pose.theta);
    }
    return out.bytes();
  }

 private:
  // slam_gmapping's updateMap: the best particle's trajectory, each reading registered with free space.
  Grid bestMap() {
    GMapping::ScanMatcher matcher;
    matcher.setLaserParameters(beams_, angles_.data(), laser_->getPose());
    matcher.setlaserMaxRange(maxRange_);
    matcher.setusableRange(maxUrange_);
    matcher.setgenerateMap(true);
    const auto &best = gsp_.getParticles()[gsp_.getBestParticleIndex()];
    const auto &p = params_;
    GMapping::Point center((p.at("xmin") + p.at("xmax")) / 2.0, (p.at("ymin") + p.at("ymax")) / 2.0);
    GMapping::ScanMatcherMap smap(center, p.at("xmin"), p.at("ymin"), p.at("xmax"), p.at("ymax"), p.at("delta"));
    for (const GMapping::GridSlamProcessor::TNode *n = best.node; n; n = n->parent) {
      if (!n->reading) continue;
      matcher.invalidateActiveArea();
      matcher.computeActiveArea(smap, n->pose, &((*n->reading)[0]));
      matcher.registerScan(smap, n->pose, &((*n->reading)[0]));
    }
    Grid grid;
    grid.width = smap.getMapSizeX();
    grid.height = smap.getMapSizeY();
    const GMapping::Point origin = smap.map2world(GMapping::IntPoint(0, 0));
    grid.x_min = origin.x;
    grid.y_min = origin.y;
    grid.delta = p.at("delta");
    grid.cells.resize(static_cast<size_t>(grid.width) * grid.height);
    for (int gx = 0; gx < grid.width; ++gx)
      for (int gy = 0; gy < grid.height; ++gy) {
        const double occ = smap.cell(GMapping::IntPoint(gx, gy));
        grid.cells[static_cast<size_t>(gy) * grid.width + gx] = occ < 0 ? -1 : (occ > occThresh_ ? 100 : 0);
      }
    return grid;
  }

  static void appendGrid(Writer &out, const Grid &grid) {
    out.put<int32_t>(grid.height);
    out.put<int32_t>(grid.width);
    out.put<double>(grid.x_min);
    out.put<double>(grid.y_min);
    out.put<double>(grid.delta);
    out.raw(grid.cells.data(), grid.cells.size());
  }

  // map_saver: a PGM with occupied 0, free 254, unknown 205, top row the highest y; a YAML beside it.
  static void writeMap(const Grid &grid, const std::string &folder) {
    std::ofstream pgm(folder + "/map.pgm", std::ios::binary);
    pgm << "P5\n# CREATOR: mogaslam-gmapping-bridge (openslam_gmapping) " << grid.delta << " m/pix\n"
        << grid.width << " " << grid.height << "\n255\n";
    for (int row = grid.height - 1; row >= 0; --row)
      for (int col = 0; col < grid.width; ++col) {
        const int8_t v = grid.cells[static_cast<size_t>(row) * grid.width + col];
        pgm.put(static_cast<char>(v < 0 ? 205 : (v >= 65 ? 0 : 254)));
      }
    if (!pgm) throw std::runtime_error("cannot write " + folder + "/map.pgm");
    std::ofstream yaml(folder + "/map.yaml");
    yaml << "image: map.pgm\nresolution: " << grid.delta << "\norigin: [" << grid.x_min << ", " << grid.y_min
         << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    if (!yaml) throw std::runtime_error("cannot write " + folder + "/map.yaml");
  }

  GMapping::GridSlamProcessor gsp_{std::cerr};
  std::unique_ptr<GMapping::RangeSensor> laser_;
  std::unique_ptr<GMapping::OdometrySensor> odometry_;
  std::map<std::string, double> params_;
  std::vector<double> angles_;
  unsigned beams_ = 0, particles_ = 0;
  double maxRange_ = 0, maxUrange_ = 0, occThresh_ = 0.25;
  unsigned long seed_ = 0;
  bool started_ = false;
};

}  // namespace

int main(int argc, char **argv) {
  if (argc > 1) {
    fprintf(stderr, "usage: %s  (speaks mogaslam's bridge protocol on stdin/stdout)\n", argv[0]);
    return 2;
  }
  std::cout.rdbuf(std::cerr.rdbuf());  // GridSlamProcessor reports to cout
  Session session;
  return bridge::serve([&](const std::string &p) { return session.init(p); },
                       [&](const std::string &p) { return session.scan(p); },
                       [&](const std::string &p) { return session.finish(p); }, uint64_t(1) << 26);
}
