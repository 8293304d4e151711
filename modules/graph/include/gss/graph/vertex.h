#pragma once
/** @file vertex.h
 *  Vertices (state blocks) of the factor graph: a value, its dimension and the additive update
 *  x <- x + dx. Each vertex knows where its unknowns sit in the solver's state vector; a fixed
 *  vertex is a constant (excluded from the unknowns), e.g. a fixed integer ambiguity or a gauge. */
#include <Eigen/Core>
#include <string>

namespace gss::graph {

/** Abstract state block. Values live in the derived class; the optimiser only sees raw doubles. */
class Vertex {
 public:
  virtual ~Vertex() = default;
  virtual int dimension() const = 0;
  /** x <- x + dx, dx of length dimension() (all our vertices live in a vector space). */
  virtual void plus(const double* dx) = 0;
  /** The value as dimension() contiguous doubles (used for backup/restore and numerical checks). */
  virtual const double* data() const = 0;
  virtual double* data() = 0;
  virtual const char* typeName() const = 0;

  bool fixed() const { return fixed_; }
  void setFixed(bool isFixed) { fixed_ = isFixed; }
  /** Position of the vertex in the graph (insertion order), assigned by Graph::addVertex. */
  int id() const { return id_; }
  /** First unknown of this vertex in the state vector, -1 when fixed or not yet numbered. */
  int stateOffset() const { return stateOffset_; }

 private:
  friend class Graph;
  bool fixed_ = false;
  int id_ = -1;
  int stateOffset_ = -1;
};

/** A vertex holding a fixed-size vector. */
template <int D>
class VectorVertex : public Vertex {
 public:
  using Value = Eigen::Matrix<double, D, 1>;
  explicit VectorVertex(const Value& initial = Value::Zero()) : value_(initial) {}
  int dimension() const override { return D; }
  void plus(const double* dx) override { value_ += Eigen::Map<const Value>(dx); }
  const double* data() const override { return value_.data(); }
  double* data() override { return value_.data(); }
  const Value& value() const { return value_; }
  void setValue(const Value& v) { value_ = v; }

 private:
  Value value_;
};

/** Receiver antenna position [m], ECEF (or any Cartesian frame the edges agree on). */
class PositionVertex : public VectorVertex<3> {
 public:
  using VectorVertex<3>::VectorVertex;
  const char* typeName() const override { return "Position"; }
};

/** Receiver velocity [m/s] in the frame of the positions. */
class VelocityVertex : public VectorVertex<3> {
 public:
  using VectorVertex<3>::VectorVertex;
  const char* typeName() const override { return "Velocity"; }
};

/** Single-difference (rover - base) carrier-phase ambiguity of one arc [cycles], a constant
 *  over its arc (paper eq. 19-21: X_b discretised as a constant, not a time series). */
class AmbiguityVertex : public VectorVertex<1> {
 public:
  explicit AmbiguityVertex(double initial_cyc = 0.0) : VectorVertex<1>(Value::Constant(initial_cyc)) {}
  const char* typeName() const override { return "Ambiguity"; }
  double cycles() const { return value()(0); }
};

/** Between-system offset of two systems' single differences on one frequency slot [m]: the
 *  receivers' differential inter-system bias plus, for phase, the two SD ambiguity gauges'
 *  difference (each system's gauge is held separately; doc/design.md "Inter-system differences").
 *  A float constant, never fixed to an integer. */
class InterSystemBiasVertex : public VectorVertex<1> {
 public:
  explicit InterSystemBiasVertex(double initial_m = 0.0) : VectorVertex<1>(Value::Constant(initial_m)) {}
  const char* typeName() const override { return "InterSystemBias"; }
  double meters() const { return value()(0); }
};

}  // namespace gss::graph
