// Starts and stops the real daemon for the browser tests. The runner (./run) sets
// MARIONETTE_BIN, MARIONETTE_PLUGINS, MARIONETTE_CONFIG, MARIONETTE_DATA_DIR, MARIONETTE_LOG and
// MARIONETTE_PID_FILE (the pid of the daemon running now, which the runner stops at the end).
import { spawn } from 'node:child_process';
import fs from 'node:fs';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export function daemon_args(port, config, data_dir) {
  return ['serve', '--config', config || process.env.MARIONETTE_CONFIG || 'config/default.json',
    '--plugin-dir', process.env.MARIONETTE_PLUGINS || 'build/plugins',
    '--data-dir', data_dir || process.env.MARIONETTE_DATA_DIR, '--port', String(port)];
}

// Starts the daemon on `port` and resolves with its URL once it serves. `options` may name another
// config, data dir, log and pid file (a second daemon); the defaults are the runner's.
export async function start_daemon(port, options = {}) {
  const log = options.log || process.env.MARIONETTE_LOG;
  const pid_file = options.pid_file || process.env.MARIONETTE_PID_FILE;
  const before = fs.existsSync(log) ? fs.readFileSync(log, 'utf8').length : 0;
  const out = fs.openSync(log, 'a');
  const child = spawn(process.env.MARIONETTE_BIN || 'build/bin/marionette', daemon_args(port, options.config, options.data_dir),
    { stdio: ['ignore', out, out] });
  child.unref();
  fs.writeFileSync(pid_file, String(child.pid));
  const deadline = Date.now() + 20000;
  while (Date.now() < deadline) {
    const text = fs.readFileSync(log, 'utf8').slice(before);
    const m = text.match(/serving (http:\/\/[0-9.]+:[0-9]+)\//);
    if (m) return m[1];
    if (child.exitCode !== null) throw new Error(`daemon exited with ${child.exitCode}:\n${text.slice(-2000)}`);
    await sleep(100);
  }
  throw new Error('daemon did not start within 20 s');
}

// Stops the daemon whose pid is in the pid file (SIGTERM) and waits until it is gone.
export async function stop_daemon(pid_file = process.env.MARIONETTE_PID_FILE) {
  const pid = Number(fs.readFileSync(pid_file, 'utf8'));
  process.kill(pid, 'SIGTERM');
  const deadline = Date.now() + 10000;
  while (Date.now() < deadline) {
    try { process.kill(pid, 0); } catch { return; }
    await sleep(50);
  }
  throw new Error(`daemon ${pid} did not stop`);
}
