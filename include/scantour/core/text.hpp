#pragma once
// External text made safe to show and to put into JSON: file names, bytes quoted from a file,
// scenario names, POI ids, instance names. They may hold any bytes (a Latin-1 "café", a broken
// file); JSON needs valid UTF-8 (nlohmann::json throws on anything else) and a terminal needs
// no control characters. Every command prints its messages and writes its JSON through here.

#include <string>
#include <string_view>
#include <utility>

namespace scantour {

/// True when `s` is valid UTF-8 (no overlong forms, no surrogates, nothing above U+10FFFF)
/// without control characters other than tab and newline: safe_text(s) == s.
bool is_safe_text(std::string_view s);

/// `s` with every byte that is not part of a valid UTF-8 sequence, and every control character
/// other than tab and newline (U+0000 to U+001F, U+007F), written as the four characters
/// "\xNN" (NN: the byte in upper-case hex); valid UTF-8 is kept as it is. A Latin-1 "café"
/// becomes "caf\xE9". The result is valid UTF-8; is_safe_text holds for it. O(size).
std::string safe_text(std::string_view s);

/// `v` in fixed notation with `decimals` digits after the point ("%.*f"; "nan", "inf" as
/// printf writes them): the numbers of messages, which name metres and seconds to the
/// centimetre or the hundredth.
std::string fixed_text(double v, int decimals = 2);

/// `v` as a person writes it: at most `decimals` digits after the point, trailing zeros and a
/// trailing point dropped ("60", "0.25", "1.5", "-3"; "nan", "inf" as printf writes them).
std::string number_text(double v, int decimals = 3);

/// Seconds for a message: "60 s", "1.5 s", "0.25 s", "1234 s" (two decimals below 10 s, one
/// below 100 s, none above; trailing zeros dropped).
std::string seconds_text(double s);

/// "1 stop", "2 stops", "0 stops": `n` and the noun, in the plural unless n is 1; `plural`
/// (default: the noun and an "s") for other plurals ("1 arc planned" needs
/// count_text(n, "arc planned", "arcs planned")).
std::string count_text(std::size_t n, const std::string& noun, const std::string& plural = "");

/// A JSON value (nlohmann::json or a type with its interface) with every string in it, object
/// keys included, passed through safe_text; numbers, booleans and nulls as they were. A value
/// whose strings are all safe already is returned unchanged.
template <class Json>
Json safe_json(Json j) {
  using String = typename Json::string_t;
  if (j.is_string()) {
    String& s = j.template get_ref<String&>();
    if (!is_safe_text(s)) s = safe_text(s);
  } else if (j.is_array()) {
    for (auto& e : j) e = safe_json(std::move(e));
  } else if (j.is_object()) {
    bool keys_safe = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      it.value() = safe_json(std::move(it.value()));
      keys_safe = keys_safe && is_safe_text(it.key());
    }
    if (!keys_safe) {
      Json out = Json::object();
      for (auto it = j.begin(); it != j.end(); ++it)
        out[safe_text(it.key())] = std::move(it.value());
      j = std::move(out);
    }
  }
  return j;
}

/// safe_json(j).dump(indent) followed by nothing: the one way scantour turns a JSON value that
/// may hold external text into bytes (a file's content or the output of --json). It never
/// throws for the text's sake.
template <class Json>
std::string json_text(Json j, int indent) {
  return safe_json(std::move(j)).dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace scantour
