#include <gss/graph/graph.h>

namespace gss::graph {

int Graph::numberUnknowns() {
  int offset = 0;
  for (auto& v : vertices_) {
    if (v->fixed()) {
      v->stateOffset_ = -1;
    } else {
      v->stateOffset_ = offset;
      offset += v->dimension();
    }
  }
  return offset;
}

double Graph::cost() const {
  double total = 0.0;
  for (const auto& e : edges_) total += e->cost();
  return total;
}

}  // namespace gss::graph
