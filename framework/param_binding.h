#pragma once
//! One declaration per parameter: a node's Params struct holds the defaults, and one binding
//! (name, member pointer, bounds, enum names, doc) drives everything else — the ParamSpec list
//! (YAML and --set parsing, range checks, the catalogue, the docs tables, the cache key), the
//! reading of a ParamSet into the struct, and the check of a struct handed to a kernel
//! directly.
//!
//!   const ParamBinding<NormalCvtParams>& normal_cvt_binding() {
//!     static const auto b = ParamBinding<NormalCvtParams>("normal-cvt")
//!         .integer("max_iterations", &NormalCvtParams::max_iterations, 1, 10000, "sweeps over all faces")
//!         .integer("threads", &NormalCvtParams::threads, 0, 1024, "0 = all cores").no_effect();
//!     return b;
//!   }
//!   spec.params = normal_cvt_binding().specs();           // in the NodeSpec
//!   NormalCvtParams p = normal_cvt_binding().read(ps);    // in the node's run
//!   normal_cvt_binding().check(p);                        // in the kernel
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "framework/errors.h"
#include "framework/params.h"

namespace patina {

template <class P>
class ParamBinding {
 public:
  //! `owner` names the node in the messages of check() ("normal-cvt: ...").
  explicit ParamBinding(std::string owner) : owner_(std::move(owner)) {}

  ParamBinding& real(std::string name, double P::*m, std::optional<double> lo, std::optional<double> hi,
                     std::string doc) {
    return add(ParamSpec::real(std::move(name), defaults_.*m, lo, hi, std::move(doc)),
               [m](P& p, const ParamSet& ps, const std::string& n) { p.*m = ps.get_real(n); },
               [m](const P& p) { return nlohmann::json(p.*m); });
  }

  template <class I, class = std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>>>
  ParamBinding& integer(std::string name, I P::*m, std::optional<double> lo, std::optional<double> hi,
                        std::string doc) {
    return add(ParamSpec::integer(std::move(name), static_cast<long long>(defaults_.*m), lo, hi, std::move(doc)),
               [m](P& p, const ParamSet& ps, const std::string& n) { p.*m = static_cast<I>(ps.get_int(n)); },
               [m](const P& p) { return nlohmann::json(static_cast<long long>(p.*m)); });
  }

  ParamBinding& boolean(std::string name, bool P::*m, std::string doc) {
    return add(ParamSpec::boolean(std::move(name), defaults_.*m, std::move(doc)),
               [m](P& p, const ParamSet& ps, const std::string& n) { p.*m = ps.get_bool(n); },
               [m](const P& p) { return nlohmann::json(p.*m); });
  }

  ParamBinding& string(std::string name, std::string P::*m, std::string doc) {
    return add(ParamSpec::string(std::move(name), defaults_.*m, std::move(doc)),
               [m](P& p, const ParamSet& ps, const std::string& n) { p.*m = ps.get_string(n); },
               [m](const P& p) { return nlohmann::json(p.*m); });
  }

  //! An enum (or any comparable type) by name: `names` lists every allowed value once. A name
  //! outside the table is refused by the ParamSpec's validation; a value outside it (a struct
  //! handed to a kernel) by check().
  template <class E>
  ParamBinding& choice(std::string name, E P::*m, std::vector<std::pair<E, std::string>> names, std::string doc) {
    std::vector<std::string> choices;
    for (auto& [v, n] : names) choices.push_back(n);
    const auto def = name_of(names, defaults_.*m);
    if (!def) throw Error(owner_ + ": default of '" + name + "' is not in its table of names");
    return add(ParamSpec::choice(std::move(name), *def, std::move(choices), std::move(doc)),
               [m, names](P& p, const ParamSet& ps, const std::string& n) {
                 const auto s = ps.get_string(n);
                 for (auto& [v, nm] : names)
                   if (nm == s) {
                     p.*m = v;
                     return;
                   }
                 throw Error("parameter '" + n + "': '" + s + "' is not one of its names");
               },
               [m, names](const P& p) {
                 const auto n = name_of(names, p.*m);
                 return n ? nlohmann::json(*n) : nlohmann::json();  // null: check() reports it
               });
  }

  //! A structured value the node validates itself (lists, maps), stored as JSON in the struct.
  ParamBinding& json(std::string name, nlohmann::json P::*m, std::string doc) {
    return add(ParamSpec::json(std::move(name), defaults_.*m, std::move(doc)),
               [m](P& p, const ParamSet& ps, const std::string& n) { p.*m = ps.get_json(n); },
               [m](const P& p) { return p.*m; });
  }

  //! The parameter declared last does not change results (threads): not in the cache key.
  ParamBinding& no_effect() {
    specs_.back().affects_result = false;
    return *this;
  }

  const std::vector<ParamSpec>& specs() const { return specs_; }

  //! The struct with every bound member set from `ps` (members not bound keep their defaults).
  P read(const ParamSet& ps) const {
    P p{};
    for (std::size_t k = 0; k < specs_.size(); ++k) readers_[k](p, ps, specs_[k].name);
    return p;
  }

  //! Every bound member as JSON, by parameter name (what read() would need to rebuild `p`).
  nlohmann::json to_json(const P& p) const {
    nlohmann::json j = nlohmann::json::object();
    for (std::size_t k = 0; k < specs_.size(); ++k) j[specs_[k].name] = writers_[k](p);
    return j;
  }

  //! The bounds and names of the binding applied to a struct handed to a kernel directly.
  //! \throw InvalidInput "OWNER: PARAM must be ..., got VALUE".
  void check(const P& p) const {
    for (std::size_t k = 0; k < specs_.size(); ++k) {
      const nlohmann::json v = writers_[k](p);
      if (v.is_null())
        throw InvalidInput(owner_ + ": " + specs_[k].name + " has a value outside " + specs_[k].range_text());
      if (v.is_number_float() && !std::isfinite(v.get<double>()))
        throw InvalidInput(owner_ + ": " + specs_[k].name + " must be a finite number, got " + v.dump());
      try {
        specs_[k].validate(v);
      } catch (const std::invalid_argument& e) {
        throw InvalidInput(owner_ + ": " + specs_[k].name + " " + e.what());
      }
    }
  }

  //! Type-erased round trip for the registry's self-check: ParamSet -> struct -> JSON.
  std::function<nlohmann::json(const ParamSet&)> echo() const {
    return [this](const ParamSet& ps) { return to_json(read(ps)); };
  }

 private:
  using Reader = std::function<void(P&, const ParamSet&, const std::string&)>;
  using Writer = std::function<nlohmann::json(const P&)>;

  template <class E>
  static std::optional<std::string> name_of(const std::vector<std::pair<E, std::string>>& names, const E& v) {
    for (auto& [e, n] : names)
      if (e == v) return n;
    return std::nullopt;
  }

  ParamBinding& add(ParamSpec spec, Reader r, Writer w) {
    for (auto& s : specs_)
      if (s.name == spec.name) throw Error(owner_ + ": parameter '" + spec.name + "' bound twice");
    specs_.push_back(std::move(spec));
    readers_.push_back(std::move(r));
    writers_.push_back(std::move(w));
    return *this;
  }

  std::string owner_;
  P defaults_{};  //!< the struct's defaults, read once
  std::vector<ParamSpec> specs_;
  std::vector<Reader> readers_;
  std::vector<Writer> writers_;
};

}  // namespace patina
