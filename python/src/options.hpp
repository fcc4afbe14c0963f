// heatpose Python bindings: the C++ options structs as Python classes, bound once each.
//
// OptionsClass<T> binds T's fields as attributes (nested options are attributes holding
// options: `o.pose.gate.image_width = 640` writes into `o`), enums as their names ('dark'),
// and adds what every options class has: keyword construction (`DecodeOptions(min_score=0.2)`,
// checked by T's C++ validate(), the field named), `validate()`, `replace(**fields)` (a
// validated copy), `repr`, `==`, copy / deepcopy and pickling (a versioned dict of the fields,
// so that a state survives a field added later). The field list is the class's `_fields`.
#pragma once

#include "common.hpp"

#include <array>
#include <string>
#include <type_traits>

namespace heatpose_python {

/// One value of an enum field and its Python name.
template <typename E>
struct Choice {
  E value;
  const char* name;
};

/// `name` of `value` in `choices`.
template <typename E, std::size_t N>
const char* choice_name(const std::array<Choice<E>, N>& choices, E value) {
  for (const Choice<E>& c : choices)
    if (c.value == value) return c.name;
  return "unknown";
}

/// The enum value called `name`: ValueError "<type>.<field> must be 'a', 'b' or 'c', got 'x'".
template <typename E, std::size_t N>
E choice_value(const std::array<Choice<E>, N>& choices, const std::string& name, const char* type, const char* field) {
  for (const Choice<E>& c : choices)
    if (name == c.name) return c.value;
  std::string names;
  for (std::size_t i = 0; i < N; ++i)
    names += std::string(i == 0 ? "" : (i + 1 == N ? " or " : ", ")) + "'" + choices[i].name + "'";
  raise_value_error(std::string(type) + "." + field + " must be " + names + ", got '" + name + "'");
}

/// `a` with T's fields given in `fields` set: TypeError naming `who`, the option and its
/// class for an unknown name or a value of the wrong type; ValueError for a bad enum name.
py::object apply_fields(py::object options, const py::dict& fields, const char* who);
std::string options_repr(const py::object& self);
bool options_equal(const py::object& self, const py::object& other);
py::object options_state(const py::object& self);
/// The dict of fields of a pickled options `state` (raise_bad_state otherwise).
py::dict options_state_fields(const py::object& state, const char* type);

template <typename T>
class OptionsClass {
 public:
  OptionsClass(py::handle scope, const char* name, const char* doc) : cls_(scope, name, doc), name_(name) {}

  /// A plain field (numbers, bools, nested options, codecs), of T or of a base B of T.
  template <typename D, typename B>
  OptionsClass& field(const char* name, D B::*member, const char* doc) {
    static_assert(std::is_base_of<B, T>::value, "OptionsClass::field: a member of T or of its base");
    cls_.def_readwrite(name, static_cast<D T::*>(member), doc);
    fields_.append(name);
    return *this;
  }

  /// An enum field, read and written as its name.
  template <typename E, typename B, std::size_t N>
  OptionsClass& choice(const char* name, E B::*base_member, const std::array<Choice<E>, N>& choices, const char* doc) {
    static_assert(std::is_base_of<B, T>::value, "OptionsClass::choice: a member of T or of its base");
    const auto member = static_cast<E T::*>(base_member);
    const auto* table = &choices;
    const char* type = name_;
    cls_.def_property(
        name, [member, table](const T& o) { return std::string(choice_name(*table, o.*member)); },
        [member, table, type, name](T& o, const std::string& v) { o.*member = choice_value(*table, v, type, name); },
        doc);
    fields_.append(name);
    return *this;
  }

  /// A field read and written through get(const T&) and set(T&, value) (e.g. a list shown as a
  /// tuple, so that an in-place append raises instead of changing a copy).
  template <typename Get, typename Set>
  OptionsClass& property(const char* name, Get get, Set set, const char* doc) {
    cls_.def_property(name, get, set, doc);
    fields_.append(name);
    return *this;
  }

  /// The class, for methods beyond the fields.
  py::class_<T>& cls() { return cls_; }

  /// Adds construction, validate, replace, repr, ==, copy and pickling; `validate(const T&)`
  /// returns T's C++ Status.
  template <typename Validate>
  py::class_<T>& finish(Validate validate) {
    const char* type = name_;
    cls_.attr("_fields") = py::tuple(fields_);
    cls_.def(py::init([type, validate](const py::kwargs& fields) { return make(type, validate, fields); }))
        .def(
            "validate", [validate](const T& o) { check(validate(o)); },
            "Raises ValueError naming the first invalid field (every call taking these options checks them too).")
        .def(
            "replace",
            [type, validate](const T& o, const py::kwargs& fields) {
              T out = apply_fields(py::cast(T(o)), fields, type).template cast<T>();
              check(validate(out));
              return out;
            },
            "A validated copy with the given fields changed.")
        .def("__repr__", &options_repr)
        .def("__eq__", &options_equal)
        .def("__copy__", [](const T& o) { return T(o); })
        .def(
            "__deepcopy__", [](const T& o, const py::dict&) { return T(o); }, py::arg("memo"))
        .def(py::pickle(&options_state, [type, validate](const py::object& state) {
          try {
            return make(type, validate, options_state_fields(state, type));
          } catch (const py::error_already_set& e) {
            if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
            raise_bad_state(type, py::str(e.value()).cast<std::string>());
          } catch (const py::builtin_exception& e) {
            raise_bad_state(type, e.what());
          }
        }));
    return cls_;
  }

 private:
  template <typename Validate>
  static T make(const char* type, const Validate& validate, const py::dict& fields) {
    T out{};
    if (fields.size() != 0) out = apply_fields(py::cast(T{}), fields, type).template cast<T>();
    check(validate(out));
    return out;
  }

  py::class_<T> cls_;
  const char* name_;
  py::list fields_;
};

/// The options a call runs with: `options` (None: T's defaults; TypeError naming `who`
/// unless it is a T) with `fields` (keyword overrides of T's fields) applied to a copy.
template <typename T>
T options_of(const py::object& options, const py::dict& fields, const char* who) {
  if (!options.is_none() && !py::isinstance<T>(options))
    raise_type_error(std::string(who) + ": options must be a heatpose." +
                     py::str(py::type::of<T>().attr("__name__")).cast<std::string>() + ", got " +
                     py::str(options.get_type().attr("__name__")).cast<std::string>());
  if (fields.size() == 0) return options.is_none() ? T{} : options.cast<T>();
  return apply_fields(options.is_none() ? py::cast(T{}) : py::cast(options.cast<T>()), fields, who).template cast<T>();
}

}  // namespace heatpose_python
