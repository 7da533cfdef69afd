// The WebSocket stream from the daemon (`/ws`), reconnected with exponential backoff
// (0.5 s doubling to 8 s, reset once a connection delivers its skeleton). With `?encoding=binary`
// in the page's address, poses come as MPOS binary messages, decoded here into the JSON pose's
// shape with the bone names of the connection's skeleton message. Main thread only.
import { api_token } from './api.js';
import { decode_mpos, requested_encoding } from './pose_decoder.js';

export class stream_connection {
  constructor({ topics, on_message, on_state }) {
    this.topics_ = topics;
    this.encoding = requested_encoding();
    this.bone_names_ = [];
    this.on_message_ = on_message;
    this.on_state_ = on_state;
    this.backoff_ = 0.5;
    this.socket_ = null;
    this.timer_ = null;
    this.reconnects = 0;
  }

  url() {
    const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
    const encoding = this.encoding === 'binary' ? '&encoding=binary' : '';
    // A browser cannot set headers on a WebSocket: the daemon's token, when it has one, goes in
    // the query.
    const token = api_token() ? `&token=${encodeURIComponent(api_token())}` : '';
    return `${scheme}//${location.host}/ws?topics=${this.topics_.join(',')}${encoding}${token}`;
  }

  open() {
    this.on_state_('connecting');
    const socket = new WebSocket(this.url());
    socket.binaryType = 'arraybuffer';
    this.socket_ = socket;
    socket.onmessage = (ev) => {
      let message;
      if (ev.data instanceof ArrayBuffer) {
        message = decode_mpos(ev.data, this.bone_names_);
        if (!message) return;
      } else {
        try { message = JSON.parse(ev.data); } catch { return; }
      }
      if (message.type === 'skeleton') {
        this.bone_names_ = (message.bones || []).map((b) => b.name);
        this.backoff_ = 0.5;
        this.on_state_('connected');
      }
      this.on_message_(message);
    };
    socket.onclose = () => {
      if (this.socket_ !== socket) return;
      this.socket_ = null;
      this.on_state_('disconnected', this.backoff_);
      this.timer_ = setTimeout(() => { this.reconnects += 1; this.open(); }, this.backoff_ * 1000);
      this.backoff_ = Math.min(this.backoff_ * 2, 8);
    };
    socket.onerror = () => {};  // onclose follows and schedules the retry
  }

  // Connects again at once (the API token changed, say).
  reconnect_now() {
    clearTimeout(this.timer_);
    const old = this.socket_;
    this.socket_ = null;
    if (old) old.close();
    this.backoff_ = 0.5;
    this.open();
  }

  // Changes the topics: at once on the open connection (a subscribe message, which replaces the
  // list) and in the address of every later one.
  set_topics(topics) {
    if (topics.join(',') === this.topics_.join(',')) return;
    this.topics_ = topics;
    this.send({ type: 'subscribe', topics });
  }

  send(message) {
    if (this.socket_ && this.socket_.readyState === WebSocket.OPEN) this.socket_.send(JSON.stringify(message));
  }
}
