// A law library that registers nothing.
#include <flotilla/law_api.h>

FLOTILLA_LAW_LIBRARY(registrar) { (void)registrar; }
