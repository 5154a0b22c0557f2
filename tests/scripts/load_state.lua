-- Loads arg.file and says how many elements it holds (ohm.load checks the
-- format and every dataset's checksum).
local d = ohm.load(arg.file)
print(string.format("load_state: %d elements", d:count()))
