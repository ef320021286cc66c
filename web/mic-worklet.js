// Push-to-talk capture: the microphone's samples (the AudioContext runs at
// 16 kHz, so the browser has resampled them) as 16-bit PCM, posted to the
// page 100 ms at a time for the WebSocket.
class MicCapture extends AudioWorkletProcessor {
  constructor() {
    super();
    this.buf = new Int16Array(1600);
    this.n = 0;
    this.port.onmessage = (e) => { if (e.data === 'flush') this.flush(); };
  }
  flush() {
    if (this.n > 0) this.port.postMessage(this.buf.slice(0, this.n).buffer);
    this.n = 0;
    this.port.postMessage('flushed');
  }
  process(inputs) {
    const ch = inputs[0] && inputs[0][0];
    if (ch) {
      for (let i = 0; i < ch.length; i++) {
        const v = Math.max(-1, Math.min(1, ch[i]));
        this.buf[this.n++] = v < 0 ? v * 0x8000 : v * 0x7fff;
        if (this.n === this.buf.length) {
          this.port.postMessage(this.buf.slice().buffer);
          this.n = 0;
        }
      }
    }
    return true;
  }
}
registerProcessor('mic-capture', MicCapture);
