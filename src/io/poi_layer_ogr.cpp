// POI layers read by GDAL/OGR (GeoPackage, GeoJSON, Shapefile, ...). GDAL is included here,
// in gpkg_writer.cpp (plan.gpkg) and in gdal_session.hpp only.

#include <cpl_conv.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>

#include <cmath>
#include <memory>

#include "gdal_session.hpp"
#include "poi_layer_readers.hpp"

namespace scantour::io::detail {
namespace {

struct CloseDataset {
  void operator()(void* ds) const { GDALClose(ds); }
};
struct DestroyFeature {
  void operator()(void* f) const { OGR_F_Destroy(f); }
};

/// The fields a POI layer may have, by index in the layer (-1: absent).
struct Fields {
  int id = -1, z = -1, priority = -1;
  int normal[3] = {-1, -1, -1};
};

/// A numeric field's value: unset when null; an error naming the field when it is not finite.
Result<std::optional<double>> number(OGRFeatureH f, OGRFieldDefnH def, int index,
                                     const std::string& where) {
  if (index < 0 || !OGR_F_IsFieldSetAndNotNull(f, index)) return std::optional<double>();
  const OGRFieldType t = OGR_Fld_GetType(def);
  const std::string name = OGR_Fld_GetNameRef(def);
  if (t != OFTReal && t != OFTInteger && t != OFTInteger64)
    return Status::Invalid(where + ": field '" + name + "' is " + OGR_GetFieldTypeName(t) +
                           ", not a number");
  const double v = OGR_F_GetFieldAsDouble(f, index);
  if (!std::isfinite(v))
    return Status::Invalid(where + ": field '" + name + "' is not a finite number");
  return std::optional<double>(v);
}

Result<RawPoi> read_feature(OGRFeatureH f, OGRFeatureDefnH defn, const Fields& fields,
                            const std::string& path) {
  RawPoi p;
  p.feature = "feature " + std::to_string(OGR_F_GetFID(f));
  const std::string where = path + ": " + p.feature;
  if (!OGR_F_IsFieldSetAndNotNull(f, fields.id))
    return Status::Invalid(where + ": field 'id' is empty");
  p.id = OGR_F_GetFieldAsString(f, fields.id);
  if (p.id.empty()) return Status::Invalid(where + ": field 'id' is empty");
  OGRGeometryH g = OGR_F_GetGeometryRef(f);
  if (!g) return Status::Invalid(where + ": has no geometry (a Point is needed)");
  if (wkbFlatten(OGR_G_GetGeometryType(g)) == wkbMultiPoint && OGR_G_GetGeometryCount(g) == 1)
    g = OGR_G_GetGeometryRef(g, 0);
  if (wkbFlatten(OGR_G_GetGeometryType(g)) != wkbPoint)
    return Status::Invalid(where + ": the geometry is a " + OGR_G_GetGeometryName(g) +
                           ", not a Point");
  if (OGR_G_IsEmpty(g)) return Status::Invalid(where + ": the Point is empty");
  p.xy = Vec2d(OGR_G_GetX(g, 0), OGR_G_GetY(g, 0));
  if (!p.xy.allFinite())
    return Status::Invalid(where + ": the Point's x or y is not a finite number");
  if (OGR_G_Is3D(g)) {
    p.z = OGR_G_GetZ(g, 0);
    if (!std::isfinite(*p.z)) return Status::Invalid(where + ": the Point's z is not finite");
  } else {
    auto z =
        number(f, fields.z < 0 ? nullptr : OGR_FD_GetFieldDefn(defn, fields.z), fields.z, where);
    if (!z.ok()) return z.status();
    p.z = *z;
  }
  auto pr = number(f, fields.priority < 0 ? nullptr : OGR_FD_GetFieldDefn(defn, fields.priority),
                   fields.priority, where);
  if (!pr.ok()) return pr.status();
  p.priority = *pr;
  if (fields.normal[0] >= 0) {
    Vec3d n;
    int set = 0;
    for (int a = 0; a < 3; ++a) {
      auto v = number(f, OGR_FD_GetFieldDefn(defn, fields.normal[a]), fields.normal[a], where);
      if (!v.ok()) return v.status();
      set += v->has_value() ? 1 : 0;
      n[a] = v->value_or(0.0);
    }
    if (set != 0 && set != 3)
      return Status::Invalid(where +
                             ": fields 'nx', 'ny', 'nz' are set only in part (all three "
                             "or none)");
    if (set == 3) p.normal = n;
  }
  return p;
}

Result<Fields> find_fields(OGRFeatureDefnH defn, const std::string& path,
                           const std::string& layer) {
  Fields f;
  f.id = OGR_FD_GetFieldIndex(defn, "id");
  f.z = OGR_FD_GetFieldIndex(defn, "z");
  f.priority = OGR_FD_GetFieldIndex(defn, "priority");
  const char* nn[3] = {"nx", "ny", "nz"};
  int found = 0;
  for (int a = 0; a < 3; ++a) {
    f.normal[a] = OGR_FD_GetFieldIndex(defn, nn[a]);
    found += f.normal[a] >= 0 ? 1 : 0;
  }
  std::string names;
  for (int i = 0; i < OGR_FD_GetFieldCount(defn); ++i)
    names += (i ? ", " : "") + std::string(OGR_Fld_GetNameRef(OGR_FD_GetFieldDefn(defn, i)));
  if (f.id < 0)
    return Status::Invalid(path + ": layer '" + layer + "' has no field 'id' (its fields: " +
                           (names.empty() ? "none" : names) + "); the POIs' ids come from it");
  if (found != 0 && found != 3)
    return Status::Invalid(path + ": layer '" + layer +
                           "' has some of the normal's fields nx, ny, nz but not all three");
  return f;
}

}  // namespace

Result<RawLayer> read_ogr_layer(const std::string& path) {
  QuietGdal quiet;
  std::unique_ptr<void, CloseDataset> ds(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR, nullptr,
                 nullptr, nullptr));
  if (!ds)
    return Status::Invalid(path + ": GDAL cannot open it as a vector layer" + gdal_message() +
                           "; POIs are read from GeoPackage, GeoJSON, Shapefile, CSV or YAML");
  CPLErrorReset();  // what the drivers that did not open it said
  const int layers = GDALDatasetGetLayerCount(ds.get());
  if (layers != 1) {
    std::string names;
    for (int i = 0; i < layers; ++i)
      names += (i ? ", " : "") + std::string(OGR_L_GetName(GDALDatasetGetLayer(ds.get(), i)));
    return Status::Invalid(path + ": holds " + std::to_string(layers) + " layers (" +
                           (names.empty() ? "none" : names) +
                           "); a POI file holds one point layer");
  }
  OGRLayerH layer = GDALDatasetGetLayer(ds.get(), 0);
  const std::string name = OGR_L_GetName(layer);
  OGRFeatureDefnH defn = OGR_L_GetLayerDefn(layer);
  auto fields = find_fields(defn, path, name);
  if (!fields.ok()) return fields.status();
  RawLayer out;
  if (OGRSpatialReferenceH srs = OGR_L_GetSpatialRef(layer)) {
    char* wkt = nullptr;
    const char* const options[] = {"FORMAT=WKT2_2019", nullptr};
    if (OSRExportToWktEx(srs, &wkt, options) == OGRERR_NONE && wkt) out.crs = wkt;
    CPLFree(wkt);
    if (out.crs.empty())
      return Status::Invalid(path + ": layer '" + name + "': its CRS cannot be written as WKT" +
                             gdal_message());
  }
  OGR_L_ResetReading(layer);
  while (true) {
    std::unique_ptr<void, DestroyFeature> f(OGR_L_GetNextFeature(layer));
    if (!f) break;
    auto p = read_feature(f.get(), defn, *fields, path);
    if (!p.ok()) return p.status();
    out.pois.push_back(std::move(p).value());
  }
  if (CPLGetLastErrorType() >= CE_Failure)
    return Status::Invalid(path + ": GDAL failed while reading layer '" + name + "'" +
                           gdal_message());
  return out;
}

}  // namespace scantour::io::detail
