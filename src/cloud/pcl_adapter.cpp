// The only translation unit of cloud/ that includes PCL. It is handed files whose header and
// size our own readers have already checked (PCL 1.13 crashes on some malformed files).

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <exception>

#include "readers.hpp"

namespace scantour::cloud::detail {
namespace {

PclTable to_table(pcl::PCLPointCloud2& blob) {
  PclTable t;
  for (const auto& f : blob.fields) t.fields.push_back({f.name, f.offset, f.datatype, f.count});
  t.point_step = blob.point_step;
  t.points = static_cast<std::uint64_t>(blob.width) * blob.height;
  t.data = std::move(blob.data);
  return t;
}

void quiet_pcl() {
  // scantour reports its own errors; PCL's console output would only repeat them.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}

}  // namespace

namespace {

template <class Reader>
Result<PclTable> load_with(const std::string& path, const char* format) {
  quiet_pcl();
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  try {
    Reader reader;
    if (reader.read(path, blob, origin, orientation, version) < 0)
      return Status::Invalid(path + ": PCL could not parse the " + format + " data");
  } catch (const std::exception& e) {
    return Status::Invalid(path + ": PCL could not parse the " + format + " data (" + e.what() +
                           ")");
  }
  return to_table(blob);
}

}  // namespace

Result<PclTable> pcl_load_pcd(const std::string& path) {
  return load_with<pcl::PCDReader>(path, "PCD");
}
Result<PclTable> pcl_load_ply(const std::string& path) {
  return load_with<pcl::PLYReader>(path, "PLY");
}

}  // namespace scantour::cloud::detail
