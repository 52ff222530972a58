/* SPDX-License-Identifier: GPL-3.0-or-later */
/*
** config.c — libFuzzer target: demon.new's checking of a configuration.
**
** The law: whatever the table, demon.new either makes a simulation or
** raises a Lua error whose message starts "demon.new: " (it names the
** function, and the key); never a crash, a sanitizer report or a hang.
**
** The input is decoded into a Lua table: each value is a number (from a
** list of ordinary and hostile ones: 0, -0, NaN, infinities, huge, tiny,
** 2^53 + 1, non-integers), a small integer, a string (the names demon
** uses, and others), a boolean, a nested table or a list; keys are the
** keys demon.new and its parts know, or list indices, or a stranger.
** Particle counts above 3000 are capped at 3000 unless beyond 2^40 (the
** engine's own limit is tested, but a million valid disks would only be
** slow, not wrong).
*/
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <lauxlib.h>
#include <lualib.h>
#include "binding.h"

typedef struct {
  const uint8_t *p;
  size_t n;
} input;

static int byte(input *in) {
  if (in->n == 0) return 0;
  in->n--;
  return *in->p++;
}

static const char *const keys[] = {
  "species", "packing", "aspect", "width", "height", "restitution", "walls", "separators",
  "temperature", "seed", "tc", "cell_size", "gravity", "drag", "flux", "name", "mass", "diameter",
  "count", "left", "right", "bottom", "top", "sawtooth", "x", "from", "to", "bogus", "pakcing",
  "threshold", "alpha", "viscoelastic", "roughness", "inertia", "vibrating", "amplitude",
  "frequency", "phase", "waveform"};
#define NKEYS (sizeof keys / sizeof *keys)

static const char *const strings[] = {
  "a", "b", "elastic", "periodic", "sawtooth", "total", "", "heavy", "light", "sine",
  "a name far longer than the thirty-one bytes allowed", "3", "0x10", "nan"};
#define NSTRINGS (sizeof strings / sizeof *strings)

static double number(int k) {
  static const double table[] = {
    0, 1, -1, 0.5, 2, 3, 0.9, 0.015, 0.3, 0.4, 0.6, 0.85, 0.9, 1e-12, 1e-300, 5e-324, 1e300,
    1.7976931348623157e308, 9007199254740993.0, 2147483647, 4294967297.0, 1e18, 100, 2.5,
    0.999999999, 1.000000001, 64, 31, 32, 1e-9};
  int n = (int)(sizeof table / sizeof *table);
  if (k == n) return NAN;
  if (k == n + 1) return INFINITY;
  if (k == n + 2) return -INFINITY;
  if (k == n + 3) return -0.0;
  return table[k % n];
}

static void value(lua_State *L, input *in, int depth, const char *key);

static void push_key(lua_State *L, input *in, lua_Integer *next) {
  int b = byte(in);
  if (b < 128) lua_pushstring(L, keys[b % NKEYS]);
  else lua_pushinteger(L, (*next)++);
}

static void table(lua_State *L, input *in, int depth) {
  int n = byte(in) % 6;
  lua_Integer next = 1;
  lua_createtable(L, 0, 0);
  for (int i = 0; i < n && in->n > 0; i++) {
    push_key(L, in, &next);
    const char *key = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : NULL;
    value(L, in, depth + 1, key);
    lua_settable(L, -3);
  }
}

static void value(lua_State *L, input *in, int depth, const char *key) {
  int b = byte(in);
  switch (b % 7) {
  case 0: {
    double x = number(byte(in));
    if (key && strcmp(key, "count") == 0 && x > 3000 && x < 0x1p40 && x == floor(x)) x = 3000;
    lua_pushnumber(L, x);
    break;
  }
  case 1: lua_pushinteger(L, (lua_Integer)(byte(in) % 200) - 3); break;
  case 2: lua_pushstring(L, strings[byte(in) % NSTRINGS]); break;
  case 3: lua_pushboolean(L, byte(in) & 1); break;
  case 4:
  case 5:
    if (depth < 4) table(L, in, depth);
    else lua_pushinteger(L, 1);
    break;
  default: lua_pushnil(L); break;
  }
}

/* In protected mode: open the libraries, decode the table, call demon.new. */
static int build_and_new(lua_State *L) {
  input *in = lua_touserdata(L, 1);
  demon_openlibs(L);
  lua_getglobal(L, "demon");
  lua_getfield(L, -1, "new");
  table(L, in, 0);
  lua_call(L, 1, 1);
  return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  lua_State *L = luaL_newstate();
  if (!L) return 0;
  input in = {data, size};
  lua_pushcfunction(L, build_and_new);
  lua_pushlightuserdata(L, &in);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    const char *msg = lua_tostring(L, -1);
    if (!msg || strncmp(msg, "demon.new: ", 11) != 0) {
      fprintf(stderr, "an error that does not name demon.new: %s\n", msg ? msg : "(not a string)");
      abort();
    }
  }
  lua_close(L);
  return 0;
}
