#pragma once
// Compile-time lists of types, for the closed sets that are listed once (the analytic shapes in
// core/geometry/shape_list.h, the lights in core/scene/lights.h): a list applied to a template
// makes the tuple of per-type groups or the variant of descriptions, and TypeWithDesc finds the
// entry that a description belongs to.
#include <type_traits>

namespace specula {

template <class... Ts>
struct TypeList {
  template <template <class...> class F>
  using apply = F<Ts...>;
};

namespace detail {
template <class T>
struct TypeTag { using type = T; };
template <class Desc, class... Ts>
struct FindByDesc;  // no entry has this Desc: incomplete, so a compile error names it
template <class Desc, class First, class... Rest>
struct FindByDesc<Desc, First, Rest...>
    : std::conditional_t<std::is_same_v<Desc, typename First::Desc>, TypeTag<First>, FindByDesc<Desc, Rest...>> {};
template <class Desc>
struct FindByDescIn {
  template <class... Ts>
  using in = typename FindByDesc<Desc, Ts...>::type;
};
}  // namespace detail

// The entry T of `List` with T::Desc = Desc.
template <class List, class Desc>
using TypeWithDesc = typename List::template apply<detail::FindByDescIn<Desc>::template in>;

}  // namespace specula
