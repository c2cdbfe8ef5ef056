#include "inputs/deck.h"
