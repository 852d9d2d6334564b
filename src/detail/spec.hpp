#pragma once
// Parser for "kind:key=value,key=value" specs (surfaces and motions).
#include <fmt/format.h>

#include <map>
#include <set>
#include <string>

#include "scanbound/error.hpp"
#include "scanbound/units.hpp"

namespace scanbound::detail {

struct Spec {
  std::string text;     // the whole spec, for messages
  std::string what;     // "surface" or "motion"
  std::string kind;
  std::map<std::string, std::string> params;

  bool has(const std::string& k) const { return params.count(k) > 0; }
  std::string param_name(const std::string& k) const { return fmt::format("{} {}.{}", what, kind, k); }
  double quantity(const std::string& k, Quantity q) const {
    auto it = params.find(k);
    if (it == params.end())
      throw InputError(param_name(k), "(missing)",
                       fmt::format("is required in '{}': write {}={} with units ({})", text, k,
                                   "VALUE", accepted_units(q)));
    return parse_quantity(it->second, q, param_name(k));
  }
  double number(const std::string& k) const {
    auto it = params.find(k);
    if (it == params.end()) throw InputError(param_name(k), "(missing)", "is required in '" + text + "'");
    return parse_number(it->second, param_name(k));
  }
  void allow(const std::set<std::string>& keys) const {
    for (const auto& [k, v] : params)
      if (!keys.count(k)) {
        std::string list;
        for (const auto& s : keys) list += (list.empty() ? "" : ", ") + s;
        throw InputError(what + " " + kind, k, "is not a parameter of " + kind + " (expected: " + list + ")");
      }
  }
  void require_no_params() const {
    if (!params.empty()) throw InputError(what, text, "takes no parameters");
  }
};

inline Spec parse_spec(const std::string& text, const std::string& what) {
  Spec s;
  s.text = text;
  s.what = what;
  auto colon = text.find(':');
  s.kind = text.substr(0, colon);
  while (!s.kind.empty() && s.kind.back() == ' ') s.kind.pop_back();
  while (!s.kind.empty() && s.kind.front() == ' ') s.kind.erase(s.kind.begin());
  if (s.kind.empty()) throw InputError(what, text, "is empty: give a kind, e.g. sine:amplitude=40um,spacing=2mm");
  if (colon == std::string::npos) return s;
  std::string rest = text.substr(colon + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    size_t comma = rest.find(',', start);
    std::string item = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) {
      auto eq = item.find('=');
      if (eq == std::string::npos)
        throw InputError(what, item, fmt::format("in '{}' is not key=value", text));
      std::string k = item.substr(0, eq), v = item.substr(eq + 1);
      if (s.params.count(k)) throw InputError(what, k, fmt::format("is given twice in '{}'", text));
      s.params[k] = v;
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return s;
}

}  // namespace scanbound::detail
