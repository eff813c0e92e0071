#pragma once
// Strong index types, so that a POI index cannot be passed where a viewpoint index is meant.

#include <cstdint>
#include <functional>

namespace scantour {

template <class Tag>
struct StrongIndex {
  std::int32_t value = -1;
  constexpr StrongIndex() = default;
  constexpr explicit StrongIndex(std::int32_t v) : value(v) {}
  constexpr explicit StrongIndex(std::size_t v) : value(static_cast<std::int32_t>(v)) {}
  constexpr bool valid() const { return value >= 0; }
  constexpr std::size_t index() const { return static_cast<std::size_t>(value); }
  friend constexpr auto operator<=>(StrongIndex, StrongIndex) = default;
};

using PoiId = StrongIndex<struct PoiTag>;
using ViewpointId = StrongIndex<struct ViewpointTag>;
using NodeIndex = StrongIndex<struct NodeTag>;

}  // namespace scantour

template <class Tag>
struct std::hash<scantour::StrongIndex<Tag>> {
  std::size_t operator()(scantour::StrongIndex<Tag> i) const noexcept {
    return std::hash<std::int32_t>()(i.value);
  }
};
