-- key=value pairs from the command line reach the script in `arg`.
print(string.format("spacing=%s %s, name=%s %s", tostring(arg.spacing), math.type(arg.spacing) and "number" or type(arg.spacing),
  tostring(arg.name), type(arg.name)))
assert(arg[0]:match("arguments%.lua$"), "arg[0] is the script path")
