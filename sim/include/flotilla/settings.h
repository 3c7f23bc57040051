// The run settings, each declared once: name, type, unit, range, default, meaning, what it
// depends on, and how it is read from and written to RunSettings. The command line's options and
// --help, Python's Scene.set / run keywords and attributes, a study's parameters, summary.json,
// `check`, the checkpoint and `flotilla settings` all come from this table; a new setting is one
// entry here (and the RunSettings field it sets).
#ifndef FLOTILLA_SETTINGS_H_
#define FLOTILLA_SETTINGS_H_

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "flotilla/simulation.h"

namespace flotilla {

// A value for a setting as a front end read it (the command line's text parsed, a Python object,
// a study's JSON value): its kind is what was given, which the setting then checks.
struct SettingValue {
  enum class Kind { kNone, kNumber, kInteger, kBool, kText, kGains, kOther };  // kOther: a kind no setting takes
  Kind kind = Kind::kNone;
  double number = 0;     // kNumber, and kInteger's value as a number
  long long integer = 0;  // kInteger
  bool out_of_range = false;  // kInteger beyond 64 bits (a front end that can hold such a value)
  bool truth = false;
  std::string text;
  std::vector<std::pair<std::string, double>> gains;
  std::string given;  // how the user wrote it, for messages ("True", "'abc'", "1.5")

  static SettingValue Number(double x, std::string given);
  static SettingValue Integer(long long x, std::string given);
  static SettingValue Bool(bool x, std::string given);
  static SettingValue Text(std::string x, std::string given);
  static SettingValue None();
};

// a value of the wrong kind (Python: TypeError), or out of the setting's range (ValueError); the
// message names the setting and the value
class SettingTypeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
class SettingValueError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct SettingSpec {
  enum class Type { kNumber, kOptionalNumber, kInteger, kBool, kText, kGains };
  std::string name;    // Python's keyword and attribute, a study's parameter, summary.json's key
  std::string option;  // the command line's ("--dt"; a flag for kBool: "--euler", "--no-disturbances")
  Type type = Type::kNumber;
  std::string unit;           // "s", or empty
  double lo = 0, hi = 0;      // kNumber, kInteger: the range (lo excluded when lo_open)
  bool lo_open = false;
  std::string range;          // the range in words ("1 ... 64"), for messages and listings
  std::vector<std::string> choices;  // kText: the values it takes (empty: any, checked when set)
  std::string default_value;  // in words ("the scene's flotilla/duration")
  std::string doc;
  std::string depends;        // what follows from it, or what it follows
  bool study = false;         // a study may vary it
  std::function<void(const Scene&, RunSettings*, const SettingValue&)> set;  // the value, checked for kind
  std::function<SettingValue(const Scene&, const RunSettings&)> get;         // as the run uses it
};

const std::vector<SettingSpec>& RunSettingSchema();
using SettingValues = std::vector<std::pair<std::string, SettingValue>>;
const SettingSpec* FindRunSetting(const std::string& name);  // null: no such setting
std::string RunSettingNames();  // "law, gains, ..." in the schema's order

// Checks the value's kind and the setting's own range, then sets it. Throws SettingTypeError or
// SettingValueError naming the setting; an unknown name is a SettingTypeError that lists the names.
void SetRunSetting(const Scene& scene, RunSettings* settings, const std::string& name, const SettingValue& value);

// The scene's settings with these values set in order (the law first: the gains are its), then
// checked as a whole (CheckRunSettings). Messages start with the scene's path.
RunSettings RunSettingsWith(const Scene& scene, SettingValues values);

// every setting of the schema, in its order, as the run uses it (`get`): summary.json's, check's
// and a checkpoint's; RunSettingsWith of them gives the run's settings back
SettingValues RunSettingValues(const Scene& scene, const RunSettings& settings);

// The rules on a whole run's settings, each checked by its owner: the steps and periods
// (ValidateRunSettings), the law and its gains (ControllerSettings). Throws std::invalid_argument.
void CheckRunSettings(const Scene& scene, const RunSettings& settings);

// the word for a setting's type in listings ("number", "integer", ...)
const char* TypeName(SettingSpec::Type type);

}  // namespace flotilla

#endif  // FLOTILLA_SETTINGS_H_
