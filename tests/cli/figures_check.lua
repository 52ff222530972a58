-- SPDX-License-Identifier: GPL-3.0-or-later
-- figures_check.lua — what a referee checks in a figure, read from its
-- gnuplot script: run as `demon tests/cli/figures_check.lua DIR...`, it
-- reads every .gp of each DIR and fails (exit 1, one line per fault,
-- naming the script and its line) when
--   * a plot is drawn without an x label or a y label in force (gnuplot's
--     labels carry from one panel of a multiplot to the next, so the rule
--     is: at every `plot`, the current xlabel and ylabel are non-empty);
--     a drawing with `unset border` (the set-up of Fig. 1) has no axes and
--     is exempt;
--   * a map (`with image`) is drawn without a colour-box label;
--   * a curve is drawn with error bars (`with yerror...`) from a column
--     that holds no finite value in the data it reads (the whole file, or
--     the block of its `index`) — one seed has no error, and a bar symbol
--     in the key for it says otherwise.  The column must be a plain
--     number, $N or ($N); an expression there is not judged;
--   * a curve with a title in the key reads no finite value from the file
--     (or the block of its `index`) in the column of its y (a plain
--     column, or the first $N of an expression): a key that names a curve
--     the plot does not draw (blocks separated by one blank line instead
--     of two leave `index 1` empty, and gnuplot only warns);
--   * one plot gives two curves the same title;
--   * curves titled "N = n..." for the same n are drawn in different
--     colours, or in gnuplot's own cycle (no `lc`), which gives an N a
--     different colour in each panel of a multiplot;
--   * a curve, titled or not, reads an `index` its file does not have;
-- and it reads every .dat of each DIR, failing when
--   * a value is inf, -inf or -nan (a mean over nothing, a division by
--     zero: never a number to plot or to quote);
--   * a value is nan in a file whose header does not say what nan means
--     there (a comment line with "nan:", e.g. "# nan: no error, one seed"):
--     a missing value must be declared, not met by surprise;
--   * a data block is empty (more than two blank lines in a row, or a
--     block of comments only): gnuplot's `index` counts it, and whatever
--     draws it draws nothing.

local faults = 0
local function fault(fmt, ...)
  faults = faults + 1
  print("FAIL: " .. string.format(fmt, ...))
end

-- The first place from `at` where stop(c) holds for a character c that
-- stands outside quotes and brackets (nil: nowhere).
local function find_top(s, at, stop)
  local depth, quote = 0, nil
  for i = at, #s do
    local c = s:sub(i, i)
    if quote then
      if c == quote then quote = nil end
    elseif c == "'" or c == '"' then quote = c
    elseif c:match("[%(%[{]") then depth = depth + 1
    elseif c:match("[%)%]}]") then depth = depth - 1
    elseif depth == 0 and stop(c) then return i end
  end
end

-- Split s at the character sep where it stands outside quotes and brackets.
local function split_top(s, sep)
  local parts, start = {}, 1
  while true do
    local i = find_top(s, start, function(c) return c == sep end)
    if not i then
      parts[#parts + 1] = s:sub(start)
      return parts
    end
    parts[#parts + 1] = s:sub(start, i - 1)
    start = i + 1
  end
end

-- The logical lines of a script (continuations joined, inline data
-- blocks `$name << EOD ... EOD` left out), with their first line number.
local function script_lines(path)
  local list, pending, first, heredoc = {}, nil, nil, nil
  local n = 0
  for line in io.lines(path) do
    n = n + 1
    if heredoc then
      if line == heredoc then heredoc = nil end
    else
      local tag = line:match("^%s*%$[%w_]+%s*<<%s*(%w+)")
      if tag then
        heredoc = tag
      else
        if not pending then pending, first = "", n end
        if line:match("\\%s*$") then
          pending = pending .. line:gsub("\\%s*$", "") .. " "
        else
          list[#list + 1] = { text = pending .. line, line = first }
          pending = nil
        end
      end
    end
  end
  return list
end

-- Call fn(block, line) for every data row of a file, block being its
-- gnuplot index (blocks are separated by two blank lines, as gnuplot
-- counts); returns the number of blocks, or nil when there is no file.
local function each_row(path, fn)
  local f = io.open(path, "r")
  if not f then return nil end
  local block, blanks, seen = 0, 0, false
  for line in f:lines() do
    if line:match("^%s*$") then
      blanks = blanks + 1
    elseif not line:match("^%s*#") then
      if seen and blanks >= 2 then block = block + 1 end
      blanks, seen = 0, true
      fn(block, line)
    end
  end
  f:close()
  return seen and block + 1 or 0
end

-- The values of column k of a data file, from block `index` (every block
-- when nil).
local function column_values(path, index, k)
  local values = {}
  local blocks = each_row(path, function(block, line)
    if index == nil or block == index then
      local i = 0
      for word in line:gmatch("%S+") do
        i = i + 1
        if i == k then values[#values + 1] = tonumber(word) or 0 / 0 end
      end
    end
  end)
  return blocks and values
end

-- How many blocks (gnuplot's index 0, 1, ...) a data file holds.
local function block_count(path) return each_row(path, function() end) end

-- The rule paper.errors_using follows when it draws bars: the same one.
local any_finite = require("demon.paper").any_finite

-- Read one token of an element: up to white space outside brackets.
local function token(s, at)
  at = s:find("%S", at)
  if not at then return nil, #s + 1 end
  local i = find_top(s, at, function(c) return c:match("%s") ~= nil end)
  if not i then return s:sub(at), #s + 1 end
  return s:sub(at, i - 1), i
end

-- One element of a plot command: its file ('' for the previous one),
-- index, using and with.
local function element(text)
  local e, at = {}, 1
  local words = {}
  while true do
    local t
    t, at = token(text, at)
    if not t then break end
    words[#words + 1] = t
  end
  local i = 1
  while words[i] and words[i]:match("^%[") do i = i + 1 end      -- ranges
  local first = words[i]
  if first and first:match("^['\"]") then e.file = first:sub(2, -2) end
  i = i + 1
  while words[i] do
    local w = words[i]
    if w == "index" or w == "i" then e.index = tonumber(words[i + 1]); i = i + 1
    elseif w == "using" or w == "u" then e.using = words[i + 1]; i = i + 1
    elseif w == "with" or w == "w" then e.with = words[i + 1]; i = i + 1
    elseif w == "title" or w == "t" then
      local q = words[i + 1] or ""
      if q:match("^['\"]") then e.title = q:sub(2, -2) end
      i = i + 1
    elseif w == "notitle" then e.title = nil
    elseif w == "lc" or w == "linecolor" or w == "lt" or w == "linetype" then
      local v = words[i + 1] or ""
      if v == "rgb" or v == "rgbcolor" then v = v .. " " .. (words[i + 2] or ""); i = i + 1 end
      e.colour = v
      i = i + 1
    end
    i = i + 1
  end
  return e
end

local function label_text(cmd)
  local s = cmd:match("^%s*set%s+%a+label%s+(['\"].-['\"])")
  if not s then return nil end
  s = s:sub(2, -2)
  return s ~= "" and s or nil
end

local function check_script(dir, name)
  local where = dir .. "/" .. name
  local state = { xlabel = nil, ylabel = nil, cblabel = nil, border = true }
  local colours = {}              -- "N = n" -> the colour its curves are drawn in
  local previous_file
  for _, l in ipairs(script_lines(where)) do
    for _, cmd in ipairs(split_top(l.text, ";")) do
      local which = cmd:match("^%s*set%s+(%a-)label%f[%s]")
      local unset = cmd:match("^%s*unset%s+(%a-)label%f[%s%z]")
      if which == "x" or which == "y" or which == "cb" then state[which .. "label"] = label_text(cmd)
      elseif unset == "x" or unset == "y" or unset == "cb" then state[unset .. "label"] = nil
      elseif cmd:match("^%s*unset%s+border") then state.border = false
      elseif cmd:match("^%s*set%s+border") then state.border = true
      elseif cmd:match("^%s*s?plot%f[%s]") then
        local args = cmd:gsub("^%s*s?plot%s*", "")
        if state.border and not state.xlabel then fault("%s line %d: a plot with no x label", where, l.line) end
        if state.border and not state.ylabel then fault("%s line %d: a plot with no y label", where, l.line) end
        local titles = {}
        for _, part in ipairs(split_top(args, ",")) do
          local e = element(part)
          if e.file == "" then e.file = previous_file elseif e.file then previous_file = e.file end
          if e.file and e.file ~= "-" and e.index then
            local blocks = block_count(dir .. "/" .. e.file)
            if blocks and e.index >= blocks then
              fault("%s line %d: %s index %d, but the file has %d block%s", where, l.line, e.file, e.index, blocks,
                    blocks == 1 and "" or "s")
            end
          end
          if e.title and e.title ~= "" then
            if titles[e.title] then fault("%s line %d: two curves titled '%s'", where, l.line, e.title) end
            titles[e.title] = true
            local n = e.title:match("^N = (%d+)")
            if n then
              local c = e.colour or "gnuplot's cycle"
              if e.colour == nil then
                fault("%s line %d: '%s' in gnuplot's own colour cycle (give each N its colour)", where, l.line, e.title)
              elseif colours[n] and colours[n] ~= c then
                fault("%s line %d: N = %s in %s, and in %s before", where, l.line, n, c, colours[n])
              end
              colours[n] = colours[n] or c
            end
            if e.file and e.using then
              local y = split_top(e.using, ":")[2] or ""
              local k = tonumber(y:match("^%(?%$?(%d+)%)?$") or y:match("%$(%d+)"))
              if k then
                local values = column_values(dir .. "/" .. e.file, e.index, k)
                if not values then
                  fault("%s line %d: %s is not there", where, l.line, e.file)
                elseif not any_finite(values) then
                  fault("%s line %d: the curve '%s' has no data: column %d of %s%s holds no finite value", where,
                        l.line, e.title, k, e.file, e.index and (" index " .. e.index) or "")
                end
              end
            end
          end
          local style = e.with or ""
          if style:match("^ima") and not state.cblabel then
            fault("%s line %d: a map with no colour-box label", where, l.line)
          end
          if style:match("^yerr") and e.using and e.file then
            local cols = split_top(e.using, ":")
            local k = cols[3] and tonumber(cols[3]:match("^%(?%$?(%d+)%)?$"))
            if k then
              local values = column_values(dir .. "/" .. e.file, e.index, k)
              if not values then
                fault("%s line %d: %s is not there", where, l.line, e.file)
              elseif not any_finite(values) then
                fault("%s line %d: %s from column %d of %s%s, which holds no finite value", where, l.line, style, k,
                      e.file, e.index and (" index " .. e.index) or "")
              end
            end
          end
        end
      end
    end
  end
end

-- ** The data files ******************************************************

local function is_bad_number(word)
  local w = word:lower()
  return w == "inf" or w == "-inf" or w == "+inf" or w == "infinity" or w == "-infinity" or w == "-nan"
end

local function check_data(dir, name)
  local where = dir .. "/" .. name
  local declared, in_header = false, true
  local block_lines, blanks, n, block = 0, 0, 0, 0
  local nan_line, bad_seen = nil, false
  for line in io.lines(where) do
    n = n + 1
    if line:match("^%s*$") then
      blanks = blanks + 1
      if blanks == 3 then fault("%s line %d: an empty data block (three blank lines in a row)", where, n) end
    elseif line:match("^%s*#") then
      if in_header and line:lower():match("nan:") then declared = true end
    else
      in_header = false
      if blanks >= 2 and block_lines == 0 and block > 0 then
        fault("%s line %d: block %d has no data row", where, n, block - 1)
      end
      if blanks >= 2 then block, block_lines = block + 1, 0 end
      if block == 0 then block = 1 end
      blanks = 0
      block_lines = block_lines + 1
      for word in line:gmatch("%S+") do
        if is_bad_number(word) and not bad_seen then
          bad_seen = true
          fault("%s line %d: the value %s", where, n, word)
        elseif word:lower() == "nan" and not nan_line then
          nan_line = n
        end
      end
    end
  end
  if nan_line and not declared then
    fault("%s line %d: nan, and the header does not say what nan means here (a line '# nan: ...')", where, nan_line)
  end
end

local checked = 0
for _, dir in ipairs(arg) do
  local p = io.popen("ls " .. "'" .. dir:gsub("'", "'\\''") .. "'")
  for name in p:lines() do
    if name:match("%.gp$") then
      check_script(dir, name)
      checked = checked + 1
    elseif name:match("%.dat$") then
      check_data(dir, name)
    end
  end
  p:close()
end
print(string.format("figures_check: %d gnuplot scripts, %d faults", checked, faults))
if checked == 0 or faults > 0 then os.exit(1) end
