function build_mex()
  % build_mex(): builds the gateway xjoint_mex for this MATLAB or Octave from src/ (the C
  % source, the C ABI's header and static library of the download, Linux x86-64), into this
  % folder. The download already holds xjoint_mex.mex for Octave; MATLAB needs its own
  % (xjoint_mex.mexa64), built once with a C compiler that `mex -setup C` knows.
  here = fileparts(mfilename('fullpath'));
  src = fullfile(here, 'src');
  lib = fullfile(src, 'libxjoint_c.a');
  if exist('OCTAVE_VERSION', 'builtin')
    % with the allocation counter, as `make matlab` builds it (xjoint_mex('allocations'))
    mkoctfile('--mex', '-O2', ['-I' src], '-DXJOINT_MEX_COUNT_ALLOCATIONS', ...
              '-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,--wrap=aligned_alloc', ...
              fullfile(src, 'xjoint_mex.c'), lib, '-lm', '-lpthread', '-ldl', '-o', fullfile(here, 'xjoint_mex.mex'));
  else
    mex('-R2017b', '-O', ['-I' src], fullfile(src, 'xjoint_mex.c'), lib, '-lm', '-lpthread', '-ldl', ...
        '-outdir', here, '-output', 'xjoint_mex');
  end
  fprintf('built %s\n', which('xjoint_mex'));
end
