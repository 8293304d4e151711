#pragma once
/** @file graph.h
 *  Owner of the vertices and edges of one factor graph. The structure (vertices, edges, which
 *  vertices are fixed) is frozen once an Optimizer is built on it; values may change freely. */
#include <gss/graph/edge.h>
#include <gss/graph/vertex.h>

#include <memory>
#include <utility>
#include <vector>

namespace gss::graph {

class Graph {
 public:
  template <class V, class... Args>
  V* addVertex(Args&&... args) {
    auto v = std::make_unique<V>(std::forward<Args>(args)...);
    V* raw = v.get();
    raw->id_ = static_cast<int>(vertices_.size());
    vertices_.push_back(std::move(v));
    return raw;
  }
  template <class E, class... Args>
  E* addEdge(Args&&... args) {
    auto e = std::make_unique<E>(std::forward<Args>(args)...);
    E* raw = e.get();
    edges_.push_back(std::move(e));
    return raw;
  }

  /** Room for this many vertices and edges (a builder that knows bounds avoids the copies and the
   *  doubled peak of growing the pointer arrays; untouched capacity is not resident). */
  void reserve(std::size_t vertices, std::size_t edges) {
    vertices_.reserve(vertices);
    edges_.reserve(edges);
  }
  /** Takes an edge made elsewhere; returns it. */
  Edge* addEdge(std::unique_ptr<Edge> e) {
    edges_.push_back(std::move(e));
    return edges_.back().get();
  }
  /** Puts `e` in place of edge `index` (destroying the old one); returns it. Once an Optimizer is
   *  built on the graph, use Optimizer::replaceEdge (it keeps the Hessian slots right). */
  Edge* replaceEdge(std::size_t index, std::unique_ptr<Edge> e) {
    edges_.at(index) = std::move(e);
    return edges_[index].get();
  }

  const std::vector<std::unique_ptr<Vertex>>& vertices() const { return vertices_; }
  const std::vector<std::unique_ptr<Edge>>& edges() const { return edges_; }

  /** Assigns state offsets to the free vertices in insertion order (fixed ones get -1) and
   *  returns the number of unknowns. */
  int numberUnknowns();
  /** Sum over edges of 1/2 rho(|R r|^2) at the current values. */
  double cost() const;

 private:
  std::vector<std::unique_ptr<Vertex>> vertices_;
  std::vector<std::unique_ptr<Edge>> edges_;
};

}  // namespace gss::graph
