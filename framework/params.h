#pragma once
//! Parameter schemas and values. One ParamSpec list per node drives YAML parsing, range
//! checks, the cache key (only parameters that affect results) and the catalogue.
#include <optional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "framework/hash.h"

namespace patina {

enum class ParamKind { Int, Real, Bool, String, Choice, Json };
const char* to_string(ParamKind k);

struct ParamSpec {
  std::string name;
  ParamKind kind = ParamKind::Real;
  nlohmann::json default_value;
  std::optional<double> min, max;    //!< inclusive bounds (Int, Real)
  std::vector<std::string> choices;  //!< Choice only
  std::string doc;                   //!< one line, with unit
  bool affects_result = true;        //!< false: not hashed into cache keys (threads, verbose)

  static ParamSpec integer(std::string name, long long def, std::optional<double> lo,
                           std::optional<double> hi, std::string doc);
  static ParamSpec real(std::string name, double def, std::optional<double> lo,
                        std::optional<double> hi, std::string doc);
  static ParamSpec boolean(std::string name, bool def, std::string doc);
  static ParamSpec string(std::string name, std::string def, std::string doc);
  static ParamSpec choice(std::string name, std::string def, std::vector<std::string> choices,
                          std::string doc);
  //! Structured value (lists, maps) validated by the node itself.
  static ParamSpec json(std::string name, nlohmann::json def, std::string doc);
  ParamSpec& no_effect() {
    affects_result = false;
    return *this;
  }

  //! "[0, 1000]", ">= 1", "one of a|b|c", ... for messages and the catalogue.
  std::string range_text() const;
  //! Converts and range-checks a raw value (from YAML or --set). Returns the canonical
  //! JSON value or throws std::invalid_argument with a message like
  //! "must be >= 1, got 0" (no location; callers prefix it).
  nlohmann::json validate(const nlohmann::json& raw) const;
  //! Parses a command-line string ("3", "0.5", "true", "[1,2]") then validates it.
  nlohmann::json parse_text(const std::string& text) const;
};

//! Effective parameters of one node: every declared name present, defaults filled in.
class ParamSet {
 public:
  ParamSet() = default;
  explicit ParamSet(std::map<std::string, nlohmann::json> values) : values_(std::move(values)) {}
  long long get_int(const std::string& name) const;
  double get_real(const std::string& name) const;
  bool get_bool(const std::string& name) const;
  std::string get_string(const std::string& name) const;
  const nlohmann::json& get_json(const std::string& name) const;
  const std::map<std::string, nlohmann::json>& values() const { return values_; }
  nlohmann::json to_json() const;
  //! Hashes the parameters that affect results, by name order, in canonical form.
  void hash_into(Hasher& h, const std::vector<ParamSpec>& specs) const;

 private:
  const nlohmann::json& at(const std::string& name) const;
  std::map<std::string, nlohmann::json> values_;
};

}  // namespace patina
