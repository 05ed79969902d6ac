#pragma once
// The one union-find `find` of the project: path halving (every node on the way is
// pointed at its grandparent; Tarjan and van Leeuwen 1984), over parent links that the
// caller stores where its loop wants them: a plain array of ids, a field of a node that
// carries a value beside the link, or links whose roots hold a flagged value instead of
// their own id.
//
// Only `find` is shared: which root survives a union is the caller's elder rule (the
// persistence engines pair the younger class with the merge), so each caller links
// `parent[young] = old` itself.
#include <type_traits>

namespace forcescape::common {

// Roots are their own parents (link(r) == r). link(y) returns a reference to y's
// parent link, an lvalue of type I.
template <class I, class Link>
inline I find_root(I x, Link&& link) {
  static_assert(std::is_integral_v<I>, "node ids are integers");
  while (link(x) != x) {
    link(x) = link(link(x));
    x = link(x);
  }
  return x;
}

// The common case: a plain array of parents.
template <class I>
inline I find_root(I* parent, I x) {
  return find_root(x, [parent](I y) -> I& { return parent[y]; });
}

// Roots marked by their link's value (marked(link(r)): e.g. a flag bit beside a birth
// rank), so a root's link is not a node id and is never copied into a child.
template <class I, class Link, class Marked>
inline I find_root_marked(I x, Link&& link, Marked&& marked) {
  static_assert(std::is_integral_v<I>, "node ids are integers");
  for (;;) {
    const I p = link(x);
    if (marked(p)) return x;
    const I pp = link(p);
    if (marked(pp)) return p;
    link(x) = pp;
    x = pp;
  }
}

}  // namespace forcescape::common
