#pragma once
// The carrier-levelled ionosphere over whole arcs (gnss/ionosphere_leveller.hpp, batch use):
// `livgo map` has the whole log, so it reads the GNSS before the run (the bag's GNSS topics
// only, or the RINEX/UBX files that replace them) and every epoch of an arc then gets the
// whole arc's level, not the running mean of the epochs so far. The running mean moves as an
// arc grows, and with it the bootstrap's GNSS-only positions that place the start of the run
// (the urban drive's first 40 s: 0.25 m).
#include <memory>
#include <optional>

#include "core/gnss.hpp"
#include "core/rtklib/rtklib_adapter.hpp"
#include "estimator/gnss/ionosphere_leveller.hpp"
#include "ingest/rosbag_source.hpp"

namespace livgo::pipeline {

class BatchIonosphere {
 public:
  // Reads the log's GNSS: `obs_paths` / `ubx_paths` when given, else the bag's GNSS topics.
  // `navigation`: the RINEX navigation files' (nullptr: the ephemerides in the inputs).
  // `spp`: the signals the pairs are chosen from (the fusion's spp section).
  BatchIonosphere(const gnss::IonosphereLevellerOptions& options, const gnss::SppOptions& spp,
                  const std::string& bag_path, ingest::RosbagSourceOptions bag_options,
                  const std::vector<std::string>& obs_paths,
                  const std::vector<std::string>& ubx_paths, const rtk::Navigation* navigation);

  // Each epoch of the run, in the order the first pass read them.
  void annotate(GnssEpoch& epoch) { leveller_.annotate(epoch, *navigation_); }

  int epochs_read() const { return epochs_; }
  int arcs() const { return arcs_; }

 private:
  std::unique_ptr<rtk::Navigation> navigation_;
  gnss::IonosphereLeveller leveller_;
  int epochs_ = 0;
  int arcs_ = 0;
};

}  // namespace livgo::pipeline
