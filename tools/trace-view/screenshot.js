// Screenshots a Chrome trace (tilelight's --trace output) in speedscope, served from
// node_modules on loopback and opened in headless Chromium, for the README.
// Usage: node screenshot.js TRACE.json OUT.png   (after `npm install` in this folder)
const puppeteer = require('puppeteer-core');
const http = require('http');
const fs = require('fs');
const path = require('path');
const root = path.join(__dirname, 'node_modules/speedscope/dist/release');
const trace = path.resolve(process.argv[2]), out = path.resolve(process.argv[3]);
const types = {'.html':'text/html','.js':'text/javascript','.css':'text/css','.json':'application/json','.wasm':'application/wasm','.png':'image/png','.woff2':'font/woff2','.ico':'image/x-icon'};
const server = http.createServer((req, res) => {
  let p = decodeURIComponent(req.url.split('?')[0].split('#')[0]);
  const file = p === '/trace.json' ? trace : path.join(root, p === '/' ? 'index.html' : p);
  fs.readFile(file, (err, data) => { if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, {'Content-Type': types[path.extname(file)] || 'application/octet-stream'}); res.end(data); });
}).listen(0, '127.0.0.1', async () => {
  const port = server.address().port;
  const browser = await puppeteer.launch({executablePath: '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox','--disable-gpu','--no-first-run','--disable-background-networking','--disable-component-update','--disable-sync']});
  const page = await browser.newPage();
  await page.setViewport({width: 1280, height: 170});
  await page.goto(`http://127.0.0.1:${port}/index.html#profileURL=http://127.0.0.1:${port}/trace.json&title=tilelight`, {waitUntil: 'networkidle0', timeout: 30000});
  await new Promise(r => setTimeout(r, 3000));
  await page.screenshot({path: out});
  await browser.close(); server.close();
});
