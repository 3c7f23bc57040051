// A law library with a new law and one whose name is taken: neither is registered.
#include <flotilla/law_api.h>

FLOTILLA_LAW_LIBRARY(registrar) {
  flotilla::LawDefinition fresh = flotilla::VelocityLaw::Definition();
  fresh.name = "fresh-law";
  registrar.Add(fresh);
  registrar.Add(flotilla::VelocityLaw::Definition());  // "velocity"
}
