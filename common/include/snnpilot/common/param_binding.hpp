// Parameters bound to the struct they configure, so that each name is written once.
//
// A ParamBinding<S> is a ParamTable (params.hpp: name, type, default, unit, range, meaning) in which every
// declaration also says where its value goes in an S. resolve() checks raw values in one place
// (resolve_params: unknown names, types, ranges, choices, each error with its file and line) and fills an
// S; read() fills an S from values already resolved (a component's ParamSet). Nothing else spells the
// names, and nothing else holds the defaults.
//
//   static const ParamBinding<Airframe> b = ParamBinding<Airframe>()
//       .bind(&Airframe::mass_kg, param_double("mass_kg", 0.035, "kg", 0.01, 0.2, "take-off mass"))
//       .bind_enum(&Airframe::layout, param_string("layout", "x", "motor layout"), kLayoutNames);
//   const Airframe a = b.resolve(raw, "airframe");
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "snnpilot/common/enum_names.hpp"
#include "snnpilot/common/params.hpp"

namespace snnpilot {

namespace param_binding_detail {
template <class T>
inline constexpr bool is_vector_v = false;
template <class T, class A>
inline constexpr bool is_vector_v<std::vector<T, A>> = true;
}  // namespace param_binding_detail

template <class S>
class ParamBinding {
 public:
  /// Stores one resolved value into an S.
  using Store = std::function<void(S&, const ParamValue&)>;

  /// `spec`'s value goes into `member`: a floating-point member takes a Double, an integer an Int, a bool
  /// a Bool and a std::string a String; a std::vector of floating-point numbers takes a DoubleList, of
  /// integers (not bool) an IntList and of std::string a StringList. A mismatch is a programming error
  /// (std::logic_error).
  template <class M>
  ParamBinding& bind(M S::*member, ParamSpec spec) {
    return bind_ref<M>(std::move(spec), [member](S& s) -> M& { return s.*member; });
  }

  /// `spec`'s value goes into a member of a member (`&S::pid, &Pid::kp`).
  template <class A, class M>
  ParamBinding& bind(A S::*outer, M A::*inner, ParamSpec spec) {
    return bind_ref<M>(std::move(spec), [outer, inner](S& s) -> M& { return (s.*outer).*inner; });
  }

  /// An enum member from a String parameter, through the enum's name table (enum_names.hpp): the
  /// table's names become the parameter's choices, and the member takes the value of the chosen one.
  template <class E, std::size_t N>
  ParamBinding& bind_enum(E S::*member, ParamSpec spec, const EnumName<E> (&names)[N]) {
    return bind_enum_ref<E>(std::move(spec), pairs(names), [member](S& s) -> E& { return s.*member; });
  }
  template <class A, class E, std::size_t N>
  ParamBinding& bind_enum(A S::*outer, E A::*inner, ParamSpec spec, const EnumName<E> (&names)[N]) {
    return bind_enum_ref<E>(std::move(spec), pairs(names),
                            [outer, inner](S& s) -> E& { return (s.*outer).*inner; });
  }

  /// Anything else: `store` puts the value where it belongs.
  ParamBinding& bind_with(ParamSpec spec, Store store) {
    table_.push_back(std::move(spec));
    stores_.push_back(std::move(store));
    return *this;
  }

  /// A key in the table that nothing here stores: the caller reads it from the resolved ParamSet itself,
  /// because its check needs other keys' values (a column list against the network kind).
  ParamBinding& declare(ParamSpec spec) {
    return bind_with(std::move(spec), [](S&, const ParamValue&) {});
  }

  const ParamTable& table() const { return table_; }

  /// Every bound value of `set` stored into `s`.
  S read(const ParamSet& set, S s = S{}) const {
    for (std::size_t k = 0; k < table_.size(); ++k) stores_[k](s, set.value(table_[k].name));
    return s;
  }

  /// Raw values checked against the table (resolve_params) and stored; the defaults fill the rest.
  S resolve(const RawParams& raw, const std::string& context) const {
    return read(resolve_params(table_, raw, context));
  }

 private:
  template <class E, std::size_t N>
  static std::vector<std::pair<std::string, E>> pairs(const EnumName<E> (&names)[N]) {
    std::vector<std::pair<std::string, E>> out;
    for (const auto& n : names) out.emplace_back(n.name, n.value);
    return out;
  }

  template <class M, class Ref>
  ParamBinding& bind_ref(ParamSpec spec, Ref ref) {
    check_type<M>(spec);
    return bind_with(std::move(spec), [ref](S& s, const ParamValue& v) { ref(s) = as<M>(v); });
  }

  template <class E, class Ref>
  ParamBinding& bind_enum_ref(ParamSpec spec, std::vector<std::pair<std::string, E>> names, Ref ref) {
    if (spec.type != ParamType::String)
      throw std::logic_error("bind_enum: `" + spec.name + "` is not a string parameter");
    spec.choices.clear();
    for (const auto& n : names) spec.choices.push_back(n.first);
    return bind_with(std::move(spec), [names, ref](S& s, const ParamValue& v) {
      for (const auto& [name, value] : names)
        if (name == std::get<std::string>(v)) ref(s) = value;
    });
  }

  template <class M>
  static void check_type(const ParamSpec& spec) {
    ParamType want;
    if constexpr (param_binding_detail::is_vector_v<M>) {
      using T = typename M::value_type;
      if constexpr (std::is_same_v<T, std::string>)
        want = ParamType::StringList;
      else if constexpr (std::is_floating_point_v<T>)
        want = ParamType::DoubleList;
      else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>)
        want = ParamType::IntList;
      else
        static_assert(std::is_same_v<T, std::string>, "bind: a list member holds numbers or strings");
    } else if constexpr (std::is_same_v<M, bool>)
      want = ParamType::Bool;
    else if constexpr (std::is_same_v<M, std::string>)
      want = ParamType::String;
    else if constexpr (std::is_floating_point_v<M>)
      want = ParamType::Double;
    else if constexpr (std::is_integral_v<M>)
      want = ParamType::Int;
    else
      static_assert(std::is_same_v<M, bool>, "bind: use bind_enum or a Store for this member type");
    if (spec.type != want)
      throw std::logic_error("bind: `" + spec.name + "` is declared " + to_string(spec.type) +
                             " but its member is " + to_string(want));
  }

  template <class M>
  static M as(const ParamValue& v) {
    if constexpr (param_binding_detail::is_vector_v<M>) {
      using T = typename M::value_type;
      if constexpr (std::is_same_v<T, std::string>) {
        return std::get<std::vector<std::string>>(v);
      } else {
        using Item = std::conditional_t<std::is_floating_point_v<T>, double, std::int64_t>;
        const auto& items = std::get<std::vector<Item>>(v);
        M out;
        out.reserve(items.size());
        for (const Item x : items) out.push_back(static_cast<T>(x));
        return out;
      }
    } else if constexpr (std::is_same_v<M, bool> || std::is_same_v<M, std::string>)
      return std::get<M>(v);
    else if constexpr (std::is_floating_point_v<M>)
      return static_cast<M>(std::get<double>(v));
    else
      return static_cast<M>(std::get<std::int64_t>(v));
  }

  ParamTable table_;
  std::vector<Store> stores_;
};

}  // namespace snnpilot
