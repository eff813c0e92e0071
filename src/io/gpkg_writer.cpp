// A GeoPackage written by GDAL/OGR into memory (/vsimem/) and handed back as bytes
// (gpkg_writer.hpp).

#include "gpkg_writer.hpp"

#include <cpl_conv.h>
#include <cpl_vsi.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include <atomic>
#include <memory>

#include "gdal_session.hpp"

namespace scantour::io::detail {
namespace {

struct CloseDataset {
  void operator()(void* ds) const {
    if (ds) GDALClose(ds);
  }
};
struct DestroyFeature {
  void operator()(void* f) const { OGR_F_Destroy(f); }
};
struct ReleaseSrs {
  void operator()(void* s) const { OSRRelease(s); }
};
using Srs = std::unique_ptr<void, ReleaseSrs>;

/// A WKT string's text: double quotes doubled (WKT2's escape).
std::string wkt_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

Result<Srs> make_srs(const GisCrs& crs) {
  Srs srs(OSRNewSpatialReference(nullptr));
  if (!srs) return Status::Internal("plan.gpkg: GDAL cannot make a CRS" + gdal_message());
  if (crs.epsg) {
    if (OSRImportFromEPSG(srs.get(), *crs.epsg) != OGRERR_NONE)
      return Status::Invalid("plan.gpkg: GDAL does not know EPSG:" + std::to_string(*crs.epsg) +
                             gdal_message());
  } else {
    // An engineering CRS: a Cartesian frame in metres that names no datum on the earth, so
    // that no reader takes its coordinates for degrees (GeoJSON would: WGS 84 by default).
    const std::string wkt = "ENGCRS[" + wkt_quoted(crs.local_name) + ",EDATUM[" +
                            wkt_quoted(crs.local_name) +
                            "],CS[Cartesian,2],AXIS[\"easting (X)\",east,ORDER[1],LENGTHUNIT["
                            "\"metre\",1]],AXIS[\"northing (Y)\",north,ORDER[2],LENGTHUNIT["
                            "\"metre\",1]]]";
    if (OSRSetFromUserInput(srs.get(), wkt.c_str()) != OGRERR_NONE)
      return Status::Internal("plan.gpkg: GDAL cannot read the local frame's WKT" + gdal_message());
  }
  OSRSetAxisMappingStrategy(srs.get(), OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

OGRFieldType ogr_type(GisType t) {
  switch (t) {
    case GisType::kInteger:
      return OFTInteger64;
    case GisType::kReal:
      return OFTReal;
    case GisType::kText:
      break;
  }
  return OFTString;
}

void set_value(OGRFeatureH f, int i, const GisValue& v) {
  if (std::holds_alternative<std::monostate>(v)) {
    OGR_F_SetFieldNull(f, i);
  } else if (const auto* n = std::get_if<long long>(&v)) {
    OGR_F_SetFieldInteger64(f, i, *n);
  } else if (const auto* d = std::get_if<double>(&v)) {
    OGR_F_SetFieldDouble(f, i, *d);
  } else {
    OGR_F_SetFieldString(f, i, std::get<std::string>(v).c_str());
  }
}

Status write_layer(GDALDatasetH ds, const GisLayer& in, OGRSpatialReferenceH srs) {
  const std::string where = "plan.gpkg: layer '" + in.name + "'";
  const OGRwkbGeometryType type = in.lines ? wkbLineString25D : wkbPoint25D;
  OGRLayerH layer = GDALDatasetCreateLayer(ds, in.name.c_str(), srs, type, nullptr);
  if (!layer) return Status::Internal(where + ": GDAL cannot create it" + gdal_message());
  for (const GisField& field : in.fields) {
    OGRFieldDefnH fd = OGR_Fld_Create(field.name.c_str(), ogr_type(field.type));
    const OGRErr e = OGR_L_CreateField(layer, fd, TRUE);
    OGR_Fld_Destroy(fd);
    if (e != OGRERR_NONE)
      return Status::Internal(where + ": GDAL cannot add field '" + field.name + "'" +
                              gdal_message());
  }
  OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
  for (std::size_t k = 0; k < in.features.size(); ++k) {
    const GisFeature& src = in.features[k];
    const std::string at = where + ", feature " + std::to_string(k + 1);
    if (src.values.size() != in.fields.size() || src.points.size() < (in.lines ? 2u : 1u) ||
        (!in.lines && src.points.size() != 1))
      return Status::Internal(at + ": " + std::to_string(src.values.size()) + " values for " +
                              std::to_string(in.fields.size()) + " fields, " +
                              std::to_string(src.points.size()) + " points");
    std::unique_ptr<void, DestroyFeature> f(OGR_F_Create(defn));
    for (std::size_t i = 0; i < src.values.size(); ++i)
      set_value(f.get(), static_cast<int>(i), src.values[i]);
    OGRGeometryH g = OGR_G_CreateGeometry(type);
    for (std::size_t i = 0; i < src.points.size(); ++i)
      OGR_G_SetPoint(g, static_cast<int>(i), src.points[i].x(), src.points[i].y(),
                     src.points[i].z());
    OGR_F_SetGeometryDirectly(f.get(), g);
    if (OGR_L_CreateFeature(layer, f.get()) != OGRERR_NONE)
      return Status::Internal(at + ": GDAL cannot write it" + gdal_message());
  }
  return Status::Ok();
}

/// A /vsimem/ file's name of its own (one per call, also from several threads).
std::string memory_path() {
  static std::atomic<unsigned long long> next{0};
  return "/vsimem/scantour_plan_" + std::to_string(next++) + ".gpkg";
}

/// The bytes of the file GDAL wrote at `path` (in memory); the file is removed.
std::string take_memory_file(const std::string& path) {
  vsi_l_offset size = 0;
  GByte* data = VSIGetMemFileBuffer(path.c_str(), &size, TRUE);
  std::string bytes;
  if (data) bytes.assign(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size));
  CPLFree(data);
  return bytes;
}

}  // namespace

Result<std::string> geopackage_bytes(const std::vector<GisLayer>& layers, const GisCrs& crs) {
  QuietGdal quiet;
  GDALDriverH driver = GDALGetDriverByName("GPKG");
  if (!driver) return Status::Internal("plan.gpkg: GDAL has no GPKG driver");
  auto srs = make_srs(crs);
  if (!srs.ok()) return srs.status();
  // The contents table's last_change: a fixed date, so that the same plan gives the same bytes.
  CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", "2000-01-01T00:00:00.000Z");
  const std::string path = memory_path();
  Status status;
  {
    std::unique_ptr<void, CloseDataset> ds(
        GDALCreate(driver, path.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!ds) {
      status = Status::Internal("plan.gpkg: GDAL cannot create it" + gdal_message());
    } else {
      // One transaction: a few thousand drive points otherwise each commit on their own.
      if (GDALDatasetStartTransaction(ds.get(), FALSE) != OGRERR_NONE)
        status = Status::Internal("plan.gpkg: GDAL cannot start a transaction" + gdal_message());
      for (const GisLayer& layer : layers) {
        if (!status.ok()) break;
        status = write_layer(ds.get(), layer, static_cast<OGRSpatialReferenceH>(srs->get()));
      }
      if (status.ok() && GDALDatasetCommitTransaction(ds.get()) != OGRERR_NONE)
        status = Status::Internal("plan.gpkg: GDAL cannot commit it" + gdal_message());
    }
  }
  CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", nullptr);
  std::string bytes = take_memory_file(path);
  // What SQLite may have left beside it (a journal), gone with it.
  for (const char* suffix : {"-journal", "-wal", "-shm"}) VSIUnlink((path + suffix).c_str());
  if (!status.ok()) return status;
  if (bytes.empty()) return Status::Internal("plan.gpkg: GDAL wrote no bytes" + gdal_message());
  return bytes;
}

}  // namespace scantour::io::detail
