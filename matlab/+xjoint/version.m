function v = version()
  % v = xjoint.version(): the xjoint release and C ABI version of the gateway.
  v = xjoint_mex('version');
end
