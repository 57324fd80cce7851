#pragma once
// One description of every scenario key (name, unit scale, allowed range),
// walked by both the loader and the writer so the two cannot drift apart.

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "config/yaml_reader.hpp"
#include "sim/scenario.hpp"

namespace cncfnn::sim::detail {

class ScenarioVisitor {
 public:
  virtual ~ScenarioVisitor() = default;
  virtual void begin(std::string_view section) = 0;
  virtual void end() = 0;
  /// value_in_struct = value_in_file * scale.
  virtual void number(std::string_view key, double& value, const config::Range& range, double scale) = 0;
  virtual void integer(std::string_view key, std::int64_t& value, std::int64_t min, std::int64_t max) = 0;
  virtual void boolean(std::string_view key, bool& value) = 0;
  virtual void text(std::string_view key, std::string& value) = 0;
  virtual void choice(std::string_view key, int& index, std::initializer_list<std::string_view> names) = 0;
  /// One name for every item or a list of one name per item (indices.size() items, `items` names them).
  virtual void choices(std::string_view key, std::span<int> indices, std::initializer_list<std::string_view> names,
                       std::string_view items) = 0;
  virtual void material(std::string_view key, MaterialCoefficients& material) = 0;
  virtual void segments(std::string_view key, CutGeometry& geometry) = 0;
};

/// Walk every key of a scenario in file order.
void visit_scenario(ScenarioVisitor& v, Scenario& s);
/// Walk the machine sections only (tool, workpiece, cutting, dynamometer, amplifier, adc, cnc).
void visit_machine(ScenarioVisitor& v, MachineConfig& m);

}  // namespace cncfnn::sim::detail
