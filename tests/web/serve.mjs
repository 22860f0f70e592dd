// Starts `stereonav run --serve 127.0.0.1:0 ARGS...` (serve) or `stereonav ARGS...` (start) and
// resolves, once it prints the live view's URL, with {child, url, output()}.
import { spawn } from 'node:child_process';

export function serve(bin, args) {
  return start(bin, ['run', '--serve', '127.0.0.1:0', ...args]);
}

export function start(bin, args) {
  const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  child.stderr.on('data', (d) => { out += d; });
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no URL printed: ${out}`)), 20000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/live view: (http:\/\/\S+)/);
      if (m) {
        clearTimeout(timer);
        resolve({ child, url: m[1], output: () => out });
      }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`stereonav exited ${code}: ${out}`));
    });
  });
}
