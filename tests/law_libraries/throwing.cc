// A law library whose registration throws after adding a law.
#include <flotilla/law_api.h>

#include <stdexcept>

FLOTILLA_LAW_LIBRARY(registrar) {
  flotilla::LawDefinition law = flotilla::VelocityLaw::Definition();
  law.name = "throwing-first";
  registrar.Add(law);
  throw std::runtime_error("no licence for this law");
}
