#pragma once
// Internal to io/: what every GDAL user of scantour needs (poi_layer_ogr.cpp reads POI layers,
// gpkg_writer.cpp writes plan.gpkg; no other file includes GDAL).

#include <cpl_error.h>
#include <gdal.h>

#include <mutex>
#include <string>

namespace scantour::io::detail {

/// GDAL's drivers registered (once per process), and its errors sent to us
/// (CPLGetLastErrorMsg, gdal_message), not to stderr, while one of these lives.
struct QuietGdal {
  QuietGdal() {
    static std::once_flag once;
    std::call_once(once, [] { GDALAllRegister(); });
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
};

/// GDAL's last error as " (message)", for the end of our own message; empty when there is none.
inline std::string gdal_message() {
  const char* m = CPLGetLastErrorMsg();
  return m && *m ? std::string(" (") + m + ")" : std::string();
}

}  // namespace scantour::io::detail
