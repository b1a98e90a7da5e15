#include "framework/params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "framework/errors.h"

namespace patina {

using nlohmann::json;

const char* to_string(ParamKind k) {
  switch (k) {
    case ParamKind::Int: return "int";
    case ParamKind::Real: return "real";
    case ParamKind::Bool: return "bool";
    case ParamKind::String: return "string";
    case ParamKind::Choice: return "choice";
    case ParamKind::Json: return "json";
  }
  return "?";
}

ParamSpec ParamSpec::integer(std::string name, long long def, std::optional<double> lo,
                             std::optional<double> hi, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = ParamKind::Int;
  p.default_value = def;
  p.min = lo;
  p.max = hi;
  p.doc = std::move(doc);
  return p;
}
ParamSpec ParamSpec::real(std::string name, double def, std::optional<double> lo,
                          std::optional<double> hi, std::string doc) {
  ParamSpec p = integer(std::move(name), 0, lo, hi, std::move(doc));
  p.kind = ParamKind::Real;
  p.default_value = def;
  return p;
}
ParamSpec ParamSpec::boolean(std::string name, bool def, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = ParamKind::Bool;
  p.default_value = def;
  p.doc = std::move(doc);
  return p;
}
ParamSpec ParamSpec::string(std::string name, std::string def, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = ParamKind::String;
  p.default_value = std::move(def);
  p.doc = std::move(doc);
  return p;
}
ParamSpec ParamSpec::choice(std::string name, std::string def, std::vector<std::string> choices,
                            std::string doc) {
  ParamSpec p = string(std::move(name), std::move(def), std::move(doc));
  p.kind = ParamKind::Choice;
  p.choices = std::move(choices);
  return p;
}
ParamSpec ParamSpec::json(std::string name, nlohmann::json def, std::string doc) {
  ParamSpec p;
  p.name = std::move(name);
  p.kind = ParamKind::Json;
  p.default_value = std::move(def);
  p.doc = std::move(doc);
  return p;
}

static std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string ParamSpec::range_text() const {
  switch (kind) {
    case ParamKind::Int:
    case ParamKind::Real:
      if (min && max) return "[" + num(*min) + ", " + num(*max) + "]";
      if (min) return ">= " + num(*min);
      if (max) return "<= " + num(*max);
      return "any " + std::string(to_string(kind));
    case ParamKind::Bool: return "true|false";
    case ParamKind::Choice: {
      std::string s = "one of ";
      for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? "|" : "") + choices[i];
      return s;
    }
    case ParamKind::String: return "text";
    case ParamKind::Json: return "structured (see doc)";
  }
  return "";
}

//! A value as the user wrote it, for messages (JSON shows NaN and infinity as null).
static std::string shown(const nlohmann::json& v) {
  if (v.is_number_float() && !std::isfinite(v.get<double>())) return num(v.get<double>());
  return v.dump();
}

//! true if a number anywhere in v is NaN or infinite
static bool has_nonfinite(const nlohmann::json& v, int depth = 0) {
  if (v.is_number_float()) return !std::isfinite(v.get<double>());
  if (depth < 64 && (v.is_array() || v.is_object()))
    for (const auto& e : v)
      if (has_nonfinite(e, depth + 1)) return true;
  return false;
}

nlohmann::json ParamSpec::validate(const nlohmann::json& raw) const {
  // text from the command line is not checked as UTF-8 like a graph file; JSON needs it
  try {
    (void)raw.dump();
  } catch (const nlohmann::json::type_error&) {
    throw std::invalid_argument("is not valid UTF-8 text: '" +
                                raw.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "'");
  }
  auto bounds = [&](double v, const nlohmann::json& got) {
    if ((min && v < *min) || (max && v > *max)) {
      std::string need = (min && max) ? "must be in " + range_text()
                         : min        ? "must be >= " + num(*min)
                                      : "must be <= " + num(*max);
      throw std::invalid_argument(need + ", got " + shown(got));
    }
  };
  switch (kind) {
    case ParamKind::Int: {
      if (raw.is_number_integer()) {
        bounds(double(raw.get<long long>()), raw);
        return raw.get<long long>();
      }
      if (raw.is_number_float()) {
        double v = raw.get<double>();
        if (std::floor(v) == v && std::isfinite(v)) {
          bounds(v, raw);
          // beyond 2^63 a double does not convert to an integer
          if (std::fabs(v) >= 9.2e18) throw std::invalid_argument("is too large for an integer, got " + shown(raw));
          return static_cast<long long>(v);
        }
      }
      throw std::invalid_argument("must be an integer, got " + shown(raw));
    }
    case ParamKind::Real: {
      if (!raw.is_number()) throw std::invalid_argument("must be a number, got " + raw.dump());
      double v = raw.get<double>();
      if (!std::isfinite(v)) throw std::invalid_argument("must be a finite number, got " + shown(raw));
      bounds(v, raw);
      return v;
    }
    case ParamKind::Bool:
      if (!raw.is_boolean()) throw std::invalid_argument("must be true or false, got " + raw.dump());
      return raw;
    case ParamKind::String:
      if (!raw.is_string()) throw std::invalid_argument("must be a string, got " + raw.dump());
      return raw;
    case ParamKind::Choice: {
      if (!raw.is_string()) throw std::invalid_argument("must be " + range_text() + ", got " + raw.dump());
      for (const auto& c : choices)
        if (c == raw.get<std::string>()) return raw;
      throw std::invalid_argument("must be " + range_text() + ", got " + raw.dump());
    }
    case ParamKind::Json:
      if (has_nonfinite(raw)) throw std::invalid_argument("must not contain NaN or infinite numbers, got " + raw.dump());
      return raw;
  }
  return raw;
}

nlohmann::json ParamSpec::parse_text(const std::string& text) const {
  nlohmann::json raw;
  if (kind == ParamKind::String || kind == ParamKind::Choice) {
    raw = text;
  } else {
    try {
      raw = nlohmann::json::parse(text);
    } catch (const nlohmann::json::out_of_range&) {
      // a number JSON cannot hold (1e999): say so rather than "not a number"
      throw std::invalid_argument("is out of range: '" + text + "'");
    } catch (const nlohmann::json::exception&) {
      if (kind == ParamKind::Json) throw std::invalid_argument("is not valid JSON: '" + text + "'");
      raw = text;  // validate() reports the type problem
    }
  }
  return validate(raw);
}

const json& ParamSet::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("internal: parameter '" + name + "' not declared");
  return it->second;
}
long long ParamSet::get_int(const std::string& name) const { return at(name).get<long long>(); }
double ParamSet::get_real(const std::string& name) const { return at(name).get<double>(); }
bool ParamSet::get_bool(const std::string& name) const { return at(name).get<bool>(); }
std::string ParamSet::get_string(const std::string& name) const { return at(name).get<std::string>(); }
const json& ParamSet::get_json(const std::string& name) const { return at(name); }

json ParamSet::to_json() const {
  json j = json::object();
  for (const auto& [k, v] : values_) j[k] = v;
  return j;
}

void ParamSet::hash_into(Hasher& h, const std::vector<ParamSpec>& specs) const {
  // values_ is a std::map: iteration is by name, so the order is canonical.
  for (const auto& [name, value] : values_) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (spec && !spec->affects_result) continue;
    h.str(name);
    if (value.is_number_float()) {
      h.str("f").f64(value.get<double>());
    } else {
      h.str(value.dump());  // nlohmann objects are key-sorted: canonical
    }
  }
}

}  // namespace patina
